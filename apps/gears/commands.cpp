/// @file
/// @brief The subcommand registry.
#include "commands.hpp"

#include <algorithm>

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

}  // namespace gears::cli
