/// @file
/// @brief `gears info FILE`: a summary of any file gears reads.
#include "commands.hpp"
#include "gears/core/error.hpp"

namespace gears::cli {

namespace {
void add_info_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("info", "Summarise a file gears reads (npz, mesh, dataset folder)");
  static std::string path;
  cmd->add_option("FILE", path, "npz file, mesh file or dataset folder")->required();
  cmd->callback(
      [] { GEARS_FAIL("info: reading '", path, "' needs the io module, not built yet"); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "info", add_info_command);

}  // namespace gears::cli
