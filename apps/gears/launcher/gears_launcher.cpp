/// @file
/// @brief `gears`, the command users run: sets the thread pools' start-up environment
/// (core/thread_env.hpp) and then starts the program proper beside it: `gears-light` for the
/// commands that need no LibTorch, else `gears-main` (program_for.hpp). With the
/// environment set before LibTorch's libraries first load, they load once: the program would
/// otherwise restart itself to apply it, loading them twice (~0.5 s of every command).
/// `gears --help` it answers itself, with gears-main's help embedded at build time.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "gears/core/thread_env.hpp"
#include "program_for.hpp"
#include "top_level_help.inc"  // kTopLevelHelp, made by launcher/embed_help.cmake

namespace {

/// gears-main's program-level help, naming this program as `argv0`.
void print_top_level_help(const char* argv0) {
  bool first = true;
  for (const char* part : kTopLevelHelp) {
    if (!first) std::fputs(argv0, stdout);
    std::fputs(part, stdout);
    first = false;
  }
}

}  // namespace

int main(int, char** argv) {
  if (gears::launcher::is_top_level_help(argv)) {
    print_top_level_help(argv[0]);
    return 0;
  }
  gears::set_quiet_thread_pool_environment();
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  std::string program = gears::launcher::program_for(argv);
  if (n > 0) {
    std::string dir(self, static_cast<size_t>(n));
    program = dir.substr(0, dir.rfind('/') + 1) + program;
  }
  ::execv(program.c_str(), argv);  // argv[0] stays the launcher's, so help shows `gears`
  std::fprintf(stderr, "gears: cannot start %s: %s (rebuild with scripts/build)\n", program.c_str(),
               std::strerror(errno));
  return 3;
}
