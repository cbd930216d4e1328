/// @file
/// @brief `gears hand pose PARAMS.npz -o OUT.npz|.obj|.ply`: hand meshes and joints from the
/// hand keys of DESIGN §4 (one frame or T).
#include <filesystem>
#include <string>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/progress.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/npz.hpp"

namespace gears::cli {

namespace {

/// A per-frame key stored as (T, n) or, for a single frame, (n); rows = T.
MatrixXfR per_frame(const Npz& npz, const std::string& key, int n) {
  if (npz.shape(key).size() == 1) {
    const Eigen::VectorXf v = npz.vector(key, n);
    return Eigen::Map<const MatrixXfR>(v.data(), 1, n);
  }
  return npz.matrix(key, -1, n);
}

void add_hand_pose_command(CLI::App& hand) {
  auto* cmd = hand.add_subcommand(
      "pose", "Pose hand meshes from hand_betas/orient/pose/transl; writes npz, obj or ply");
  static std::string input, output, hand_path, side;
  static int frame = -1;
  cmd->add_option("PARAMS", input,
                  "npz with hand_orient, hand_pose (one frame or T), optional "
                  "hand_betas and hand_transl")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", output,
                  "out.npz (verts (T,V,3), joints (T,21,3)) or out.obj / out.ply (one frame)")
      ->required()
      ->check(output_file({".npz", ".obj", ".ply"}));
  cmd->add_option("--hand", hand_path, "hand file (default: the open hand of the side)");
  cmd->add_option("--side", side, "right or left (default: the file's 'side' key, else right)")
      ->check(CLI::IsMember({"right", "left"}));
  cmd->add_option("--frame", frame, "pose only frame N (default: all frames; frame 0 for a mesh)")
      ->check(non_negative());
  cmd->callback([] {
    const Npz npz = Npz::load(input);
    const MatrixXfR orient = per_frame(npz, "hand_orient", 3);
    const MatrixXfR pose = per_frame(npz, "hand_pose", 45);
    const int T = static_cast<int>(orient.rows());
    GEARS_CHECK(T > 0, input, ": key 'hand_orient' has no frames");
    GEARS_CHECK(pose.rows() == T, input, ": 'hand_pose' has ", pose.rows(),
                " frames but 'hand_orient' has ", T);
    MatrixXfR transl = MatrixXfR::Zero(T, 3);
    if (npz.has("hand_transl")) transl = per_frame(npz, "hand_transl", 3);
    GEARS_CHECK(transl.rows() == T, input, ": 'hand_transl' has ", transl.rows(),
                " frames but 'hand_orient' has ", T);
    std::string s = side;
    if (s.empty()) s = npz.has("side") ? npz.str("side") : "right";
    const HandModel model = load_hand(hand_path, s);
    Eigen::VectorXf betas;
    if (npz.has("hand_betas")) betas = npz.vector("hand_betas");
    GEARS_CHECK(betas.size() <= model.num_betas(), input, ": 'hand_betas' has ", betas.size(),
                " entries but the hand has ", model.num_betas(), " shape components");

    const std::string ext = std::filesystem::path(output).extension().string();
    const bool mesh = ext == ".obj" || ext == ".ply";
    GEARS_CHECK(frame < T, "hand pose: --frame ", frame, " but ", input, " has ", T, " frames");
    const int first = frame >= 0 ? frame : 0;
    const int count = (frame >= 0 || mesh) ? 1 : T;

    auto pose_frame = [&](int t) {
      HandPose p;
      p.betas = betas;
      p.theta.row(0) = orient.row(t);
      for (int k = 0; k < 15; ++k) p.theta.row(1 + k) = pose.row(t).segment<3>(3 * k);
      p.transl = transl.row(t).transpose();
      return pose_hand(model, p);
    };
    if (mesh) {
      write_mesh(output, pose_frame(first).verts, model.faces);
      log_info("wrote " + output + ": frame " + std::to_string(first));
      return;
    }
    const int V = model.num_verts();
    MatrixXfR verts(count, 3 * V), joints(count, 3 * kNumJoints);
    ProgressBar bar(count, "posing", "frames");
    for (int i = 0; i < count; ++i) {
      const PosedHand h = pose_frame(first + i);
      verts.row(i) = Eigen::Map<const Eigen::RowVectorXf>(h.verts.data(), 3 * V);
      joints.row(i) = Eigen::Map<const Eigen::RowVectorXf>(h.joints.data(), 3 * kNumJoints);
      bar.tick();
    }
    bar.finish();
    Npz out;
    out.set("verts", verts, {count, V, 3});
    out.set("joints", joints, {count, kNumJoints, 3});
    out.set_string("side", s);
    out.save(output);  // atomic
    log_info("wrote " + output + ": " + std::to_string(count) + " frames");
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("hand", "pose", add_hand_pose_command);

}  // namespace gears::cli
