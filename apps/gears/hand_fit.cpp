/// @file
/// @brief `gears hand fit JOINTS.npz -o PARAMS.npz`: fit hand shape and poses to a joint
/// sequence (paper Eq. 13–14).
#include <chrono>
#include <string>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/format.hpp"
#include "gears/core/log.hpp"
#include "gears/hand/fit_hand.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/io/npz.hpp"

namespace gears::cli {

namespace {

void add_hand_fit_command(CLI::App& hand) {
  auto* cmd = hand.add_subcommand(
      "fit",
      "Fit hand shape and per-frame poses to joints (T,21,3); writes the hand keys of DESIGN §4");
  static std::string input, output, hand_path, side;
  static FitOptions opt;
  cmd->add_option("JOINTS", input, "npz with key 'joints' (T,21,3) or (21,3); other keys are kept")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", output, "output npz (input keys + hand_* keys)")
      ->required()
      ->check(output_file({".npz"}));
  cmd->add_option("--hand", hand_path, "hand file (default: the open hand of the side)");
  cmd->add_option("--side", side, "right or left (default: the file's 'side' key, else right)")
      ->check(CLI::IsMember({"right", "left"}));
  cmd->add_option("--w-beta", opt.w_beta, "shape prior weight (w1)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--w-pose", opt.w_pose, "pose prior weight (w2)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--w-smooth", opt.w_smooth, "pose velocity weight (w3)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--w-accel", opt.w_accel, "joint acceleration weight (w4)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--w-limits", opt.w_limits, "joint limit penalty weight")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--adam-steps", opt.adam_steps, "Adam steps")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--lbfgs-steps", opt.lbfgs_steps, "L-BFGS iterations")
      ->capture_default_str()
      ->check(non_negative());
  cmd->callback([] {
    Npz npz = Npz::load(input);
    const auto& shape = npz.shape("joints");
    MatrixXfR joints;
    if (shape.size() == 2) {
      npz.check_shape("joints", {kNumJoints, 3});
      const MatrixXfR j = npz.matrix("joints", kNumJoints, 3);
      joints = Eigen::Map<const MatrixXfR>(j.data(), 1, 3 * kNumJoints);
    } else {
      npz.check_shape("joints", {-1, kNumJoints, 3});
      joints = npz.matrix("joints", -1, 3 * kNumJoints);
    }
    const int T = static_cast<int>(joints.rows());
    GEARS_CHECK(T > 0, input, ": key 'joints' has no frames");
    std::string s = side;
    if (s.empty()) s = npz.has("side") ? npz.str("side") : "right";
    const HandModel model = load_hand(hand_path, s);

    const auto t0 = std::chrono::steady_clock::now();
    const FitResult fit = fit_hand(model, joints, opt);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    npz.set("hand_betas", fit.betas);
    npz.set("hand_orient", fit.orient);
    npz.set("hand_pose", fit.pose);
    npz.set("hand_transl", fit.transl);
    npz.set("joints", fit.joints, {T, kNumJoints, 3});
    npz.set_string("side", s);
    npz.save(output);  // atomic
    log_info("fitted " + std::to_string(T) + " frames in " + fixed(secs, 1) +
             " s: mean joint error " + fixed(1e3 * fit.mpjpe, 2) + " mm; wrote " + output);
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("hand", "fit", add_hand_fit_command);

}  // namespace gears::cli
