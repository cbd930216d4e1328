/// @file
/// @brief `gears hand`: the command group of the hand model (make, fit, pose).
#include "commands.hpp"

namespace gears::cli {

namespace {

void add_hand_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "hand", "The hand model: generate the open hand, fit hands to joints, pose hand meshes");
  cmd->require_subcommand(1);
}

}  // namespace

GEARS_REGISTER_COMMAND("", "hand", add_hand_command);

}  // namespace gears::cli
