/// @file
/// @brief `gears render FILE.glb -o OUT.png [--frames 0,30,60] [--size 960x720] [--view close]`:
/// pictures of chosen frames, taken by headless Chromium (playwright-core) on the web viewer.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <regex>
#include <sstream>
#include <vector>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/io/file_info.hpp"
#include "viewer_server.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace gears::cli {

namespace {

/// Runs `argv` (searched on PATH) and returns its exit code; -1 when it cannot start.
int run_process(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "render", "Pictures of frames of an exported .glb (headless Chromium on the web viewer)");
  static std::string file, out, frames = "0", size = "960x720", view = "clip";
  cmd->add_option("FILE", file, ".glb written by `gears export`")
      ->required()
      ->check(input_file({".glb"}, "write one with `gears export SEQ.npz -o OUT.glb`"));
  cmd->add_option("-o,--output", out, "PNG to write; several frames make one horizontal strip")
      ->required()
      ->check(output_file({".png"}));
  cmd->add_option("--frames", frames, "comma-separated frame numbers")->capture_default_str();
  cmd->add_option("--size", size, "WIDTHxHEIGHT of each frame's picture")->capture_default_str();
  cmd->add_option("--view", view,
                  "clip: every frame from the camera fitted to the whole clip; close: each frame "
                  "a close-up of its hand and object, from the same direction")
      ->check(CLI::IsMember({"clip", "close"}))
      ->capture_default_str();
  cmd->callback([] {
    GEARS_CHECK(std::regex_match(frames, std::regex(R"(\d+(,\d+)*)")),
                "render: --frames must be comma-separated frame numbers, e.g. 0,30,60; got '",
                frames, "'");
    GEARS_CHECK(std::regex_match(size, std::regex(R"([1-9]\d{1,4}x[1-9]\d{1,4})")),
                "render: --size must be WIDTHxHEIGHT, e.g. 960x720; got '", size, "'");
    const int T = gears_glb_frames(file);
    GEARS_CHECK(T != -1, "render: ", file,
                " was not written by gears (no gears animation in it); render a `gears export` "
                ".glb");
    std::istringstream list(frames);
    for (std::string f; std::getline(list, f, ',');)
      GEARS_CHECK(f.size() < 10 && std::stoi(f) < T, "render: frame ", f,
                  " is past the last frame of ", file, " (", T - 1, ")");
    const std::string viewer = find_viewer_dir();
    GEARS_CHECK(fs::exists(viewer + "/node_modules/playwright-core"), "render: ", viewer,
                "/node_modules/playwright-core is missing; run scripts/setup-viewer");
    const char* chromium = std::getenv("GEARS_CHROMIUM");
    const std::string browser = chromium && *chromium ? chromium : "/usr/bin/chromium";
    GEARS_CHECK(::access(browser.c_str(), X_OK) == 0, "render: Chromium not found at ", browser,
                "; install Debian's chromium (scripts/setup) or set GEARS_CHROMIUM");

    ViewerServer server(viewer + "/dist", file, 0);
    server.start();
    const int rc = run_process({"node", viewer + "/scripts/render.mjs", "--url", server.url(),
                                "--out", fs::absolute(out).string(), "--frames", frames, "--size",
                                size, "--view", view});
    server.stop();
    GEARS_CHECK(rc != -1, "render: cannot run node; install nodejs (scripts/setup)");
    GEARS_CHECK(rc == 0, "render: the browser step failed (exit code ", rc,
                "); its message is above");
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "render", add_render_command);

}  // namespace gears::cli
