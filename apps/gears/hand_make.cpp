/// @file
/// @brief `gears hand make`: generate the open hand (docs/HAND.md) into a hand file.
#include <chrono>
#include <string>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/hand/open_hand.hpp"

namespace gears::cli {

namespace {

void add_hand_make_command(CLI::App& hand) {
  auto* cmd = hand.add_subcommand(
      "make", "Generate the open hand (procedural, deterministic, MANO layout) into a hand file");
  static OpenHandOptions options;
  static std::string output;
  cmd->add_option("--side", options.side, "right or left (the mirror image)")
      ->check(CLI::IsMember({"right", "left"}))
      ->capture_default_str();
  cmd->add_option("-o,--output", output, "output hand file (.npz, DESIGN §4)")
      ->required()
      ->check(output_file({".npz"}));
  cmd->add_option("--vertices", options.target_vertices, "vertex budget, 1000–3000")
      ->capture_default_str();
  cmd->add_option("--hand-length", options.hand_length,
                  "wrist crease to middle fingertip of the β = 0 hand, metres")
      ->capture_default_str();
  cmd->add_option("--grid-spacing", options.grid_spacing, "marching-cubes spacing, metres")
      ->capture_default_str();
  cmd->callback([] {
    const auto t0 = std::chrono::steady_clock::now();
    const HandModel m = make_open_hand(options);
    m.save(output);  // atomic: temporary file, then rename
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    log_info("wrote " + output + ": open " + m.side + " hand, " + std::to_string(m.num_verts()) +
             " vertices, " + std::to_string(m.faces.rows()) + " faces, " +
             std::to_string(m.num_betas()) + " shape components (" + std::to_string(s) + " s)");
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("hand", "make", add_hand_make_command);

}  // namespace gears::cli
