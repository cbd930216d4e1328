/// @file
/// @brief The subcommand registry.
#include "commands.hpp"

#include "gears/core/error.hpp"
#include "gears/core/format.hpp"
#include "gears/core/paths.hpp"

#include <algorithm>
#include <cmath>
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

void check_command_words(const CLI::App& app, int argc, const char* const* argv) {
  const CLI::App* level = &app;
  std::string path = "gears";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (!word.empty() && word[0] == '-') {
      if (level == &app) continue;  // the leading flags: -q, -v, --help, --version
      return;                       // a command's own options: CLI11 checks them
    }
    const std::vector<const CLI::App*> subs = level->get_subcommands({});
    if (subs.empty()) return;
    const auto named = std::find_if(subs.begin(), subs.end(),
                                    [&](const CLI::App* sub) { return sub->get_name() == word; });
    if (named != subs.end()) {
      level = *named;
      path += " " + word;
      continue;
    }
    std::vector<std::string> names;
    for (const CLI::App* sub : subs) names.push_back(sub->get_name());
    GEARS_FAIL("unknown command '", word, "'", did_you_mean(word, names), "; `", path,
               " --help` lists the commands");
  }
}

void add_penetration_options(CLI::App* cmd, float& weight, int& vertices, const std::string& fits) {
  cmd->add_option("--penetration-weight", weight,
                  "Weight of the hand-object penetration term in " + fits +
                      " (0: off, the paper's fit; docs/HAND.md)")
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("--penetration-vertices", vertices,
                  "Hand vertices the penetration term reads, spread by farthest-point sampling "
                  "(0: all; fewer is faster)")
      ->check(non_negative())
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
        if (fs::is_directory(p, ec))
          return "cannot write '" + path + "': it is a folder; give a file name";
        if (!p.parent_path().empty() && !fs::is_directory(p.parent_path(), ec))
          return "cannot write '" + path + "': " +
                 (fs::exists(p.parent_path(), ec)
                      ? "'" + p.parent_path().string() + "' is a file, not a folder"
                      : "folder '" + p.parent_path().string() +
                            "' does not exist; create it first");
        return std::string();
      },
      extensions.empty() ? "OUTPUT" : "OUTPUT (" + list + ")");
}

namespace {

/// A finite number at or above `min` (strictly above when `strict`).
CLI::Validator number_from(double min, bool strict, const std::string& what) {
  return CLI::Validator(
      [min, strict, what](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v))
          return "'" + text + "' is not a finite number";
        if (strict ? v > min : v >= min) return std::string();
        return "must be " + what + ", got " + text;
      },
      "");
}

}  // namespace

CLI::Validator positive() {
  return number_from(0, true, "positive");
}
CLI::Validator non_negative() {
  return number_from(0, false, "0 or more");
}
CLI::Validator at_least(double min) {
  return number_from(min, false, detail::concat("at least ", min));
}

CLI::Validator input_file(std::vector<std::string> extensions, std::string hint) {
  std::string list;  // ".glb or .gltf"
  for (const std::string& e : extensions) list += (list.empty() ? "" : " or ") + e;
  return CLI::Validator(
      [extensions, list, hint](std::string& path) -> std::string {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (!fs::exists(path, ec)) return "'" + path + "' does not exist; check the path";
        if (fs::is_directory(path, ec)) return "'" + path + "' is a folder, not a file";
        if (std::find(extensions.begin(), extensions.end(), lower_extension(path)) ==
            extensions.end())
          return "'" + path + "' is not a " + list + " file" + (hint.empty() ? "" : "; " + hint);
        return std::string();
      },
      "FILE (" + list + ")");
}

CLI::Validator output_folder() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (fs::exists(path, ec) && !fs::is_directory(path, ec))
          return "'" + path + "' is a file, and this output is a folder; give a folder's name";
        for (fs::path up = fs::path(path).parent_path(); !up.empty() && up != up.root_path();
             up = up.parent_path())
          if (fs::exists(up, ec) && !fs::is_directory(up, ec))
            return "cannot make '" + path + "': '" + up.string() + "' is a file";
        return std::string();
      },
      "FOLDER");
}

}  // namespace gears::cli
