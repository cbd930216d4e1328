/// @file
/// @brief The subcommand registry.
#include "commands.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

namespace gears::cli {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

void add_registered_commands(CLI::App& app) {
  std::vector<CommandEntry> entries = command_registry();
  std::stable_sort(entries.begin(), entries.end(),
                   [](const CommandEntry& a, const CommandEntry& b) {
                     return std::make_pair(a.parent, a.name) < std::make_pair(b.parent, b.name);
                   });
  for (const CommandEntry& e : entries) {
    if (e.parent.empty()) e.add(app);
  }
  for (const CommandEntry& e : entries) {
    if (e.parent.empty()) continue;
    CLI::App* parent = app.get_subcommand(e.parent);  // throws if the parent is missing
    e.add(*parent);
  }
}

void add_penetration_options(CLI::App* cmd, float& weight, int& vertices, const std::string& fits) {
  cmd->add_option("--penetration-weight", weight,
                  "Weight of the hand-object penetration term in " + fits +
                      " (0: off, the paper's fit; docs/HAND.md)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--penetration-vertices", vertices,
                  "Hand vertices the penetration term reads, spread by farthest-point sampling "
                  "(0: all; fewer is faster)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

CLI::Validator output_file(std::vector<std::string> extensions) {
  std::string list;  // ".npz, .obj, .ply"
  for (const std::string& e : extensions) list += (list.empty() ? "" : ", ") + e;
  return CLI::Validator(
      [extensions, list](std::string& path) -> std::string {
        namespace fs = std::filesystem;
        const fs::path p(path);
        if (!extensions.empty() && std::find(extensions.begin(), extensions.end(),
                                             p.extension().string()) == extensions.end())
          return "'" + path + "' must end in " + list;
        std::error_code ec;
        if (!p.parent_path().empty() && !fs::is_directory(p.parent_path(), ec))
          return "cannot write '" + path + "': folder '" + p.parent_path().string() +
                 "' does not exist; create it first";
        return std::string();
      },
      extensions.empty() ? "OUTPUT" : "OUTPUT (" + list + ")");
}

}  // namespace gears::cli
