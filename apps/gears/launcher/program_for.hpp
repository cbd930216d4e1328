/// @file
/// @brief Which program the `gears` launcher starts for a command line: `gears-light`, the
/// commands that need no LibTorch (viewing, exporting, inspecting, posing the hand), or
/// `gears-main`, all of them. Loading LibTorch and the ~290 libraries Debian's build of it
/// brings takes about a second before any command runs; `gears-light` starts in a few ms.
#pragma once

#include <cstring>

namespace gears::launcher {

/// The top-level commands `gears-light` holds (apps/gears/CMakeLists.txt builds it from their
/// files), and the `hand` subcommands it holds.
inline bool is_light_command(const char* name) {
  for (const char* light : {"export", "info", "render", "task", "view"})
    if (std::strcmp(name, light) == 0) return true;
  return false;
}
inline bool is_light_hand_command(const char* name) {
  return std::strcmp(name, "make") == 0 || std::strcmp(name, "pose") == 0;
}

/// The global flags that may come before a command; any other option there (`--version`, a
/// typo, `--help` with more after it) goes to `gears-main`, which knows every command.
inline bool is_global_flag(const char* arg) {
  for (const char* flag : {"-q", "--quiet", "-v", "--verbose"})
    if (std::strcmp(arg, flag) == 0) return true;
  return false;
}

/// Where the command starts: the index of the first argument after the global flags.
inline int command_index(char** argv) {
  int i = 1;
  while (argv[i] != nullptr && is_global_flag(argv[i])) ++i;
  return i;
}

/// True for `gears --help` (or `-h`) alone, after any global flags: the launcher prints the
/// program-level help itself, embedded at build time from `gears-main --help`.
inline bool is_top_level_help(char** argv) {
  const int i = command_index(argv);
  return argv[i] != nullptr && argv[i + 1] == nullptr &&
         (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0);
}

/// "gears-light" when the command line names a light command, else "gears-main".
/// `argv` is null-terminated, `argv[0]` the program.
inline const char* program_for(char** argv) {
  const int i = command_index(argv);
  if (argv[i] == nullptr) return "gears-main";
  if (is_light_command(argv[i])) return "gears-light";
  // `gears hand --help` lists fit too, so only `hand make|pose ...` is light.
  if (std::strcmp(argv[i], "hand") == 0 && argv[i + 1] != nullptr &&
      is_light_hand_command(argv[i + 1]))
    return "gears-light";
  return "gears-main";
}

}  // namespace gears::launcher
