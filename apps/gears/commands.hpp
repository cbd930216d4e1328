/// @file
/// @brief Self-registration of subcommands: each subcommand's source file registers itself,
/// so adding a command touches only its own file.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace gears::cli {

/// Adds one subcommand (with its options, --help and callback) under `parent`.
using CommandAdder = void (*)(CLI::App& parent);

struct CommandEntry {
  std::string parent;  ///< "" for a top-level command, else the parent's name (e.g. "hand")
  std::string name;    ///< for ordering in --help
  CommandAdder add;
};

/// All registered commands, in registration order.
std::vector<CommandEntry>& command_registry();

struct CommandRegistration {
  CommandRegistration(std::string parent, std::string name, CommandAdder add) {
    command_registry().push_back({std::move(parent), std::move(name), add});
  }
};

/// Adds every registered command to `app`: top-level ones first (sorted by name), then the
/// nested ones under their parents.
void add_registered_commands(CLI::App& app);

/// Fails with "unknown command 'X' (did you mean 'Y'?)" when a word of the command line where
/// a subcommand belongs (after the leading flags: `gears WORD`, `gears hand WORD`) names none;
/// CLI11 alone says "A subcommand is required".
void check_command_words(const CLI::App& app, int argc, const char* const* argv);

/// --penetration-weight and --penetration-vertices of fitting's hand–object penetration term
/// (FitOptions::w_penetration, penetration_vertices), bound to `weight` and `vertices`; `fits`
/// says in the help which fits get it.
void add_penetration_options(CLI::App* cmd, float& weight, int& vertices, const std::string& fits);

/// A check for an output file option, run when the command line is parsed, before any work:
/// the file's folder must exist, and its name must end in one of `extensions` (none: any).
/// Without it a command could run for minutes and then fail to write its result.
CLI::Validator output_file(std::vector<std::string> extensions = {});

/// Checks for a number option with messages a user can read (CLI11's PositiveNumber prints
/// its bound, DBL_MAX, in full): a finite value > 0, ≥ 0, or ≥ `min`.
CLI::Validator positive();
CLI::Validator non_negative();
CLI::Validator at_least(double min);

/// A check for an input file option: it must exist, be a file, and end in one of `extensions`
/// (case ignored); `hint` follows the message for another extension.
CLI::Validator input_file(std::vector<std::string> extensions, std::string hint);

/// A check for an output folder option (made if missing): the path must not be a file.
CLI::Validator output_folder();

}  // namespace gears::cli

#define GEARS_CLI_CONCAT_(a, b) a##b
#define GEARS_CLI_CONCAT(a, b) GEARS_CLI_CONCAT_(a, b)
/// Registers `adder` as the subcommand `name` under `parent` ("" = top level).
#define GEARS_REGISTER_COMMAND(parent, name, adder)                                      \
  static const ::gears::cli::CommandRegistration GEARS_CLI_CONCAT(gears_cmd_, __LINE__)( \
      parent, name, adder)
