/// @file
/// @brief Registration of the gears subcommands; one source file per subcommand.
#pragma once

#include <CLI/CLI.hpp>

namespace gears::cli {

// Each adds its subcommand (with its own --help) to the app.
void add_info_command(CLI::App& app);

}  // namespace gears::cli
