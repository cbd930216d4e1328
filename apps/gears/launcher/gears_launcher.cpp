/// @file
/// @brief `gears`, the command users run: sets the thread pools' start-up environment
/// (core/thread_env.hpp) and then starts the program proper beside it: `gears-light` for the
/// commands that need no LibTorch, else `gears-main` (program_for.hpp). With the
/// environment set before LibTorch's libraries first load, they load once: the program would
/// otherwise restart itself to apply it, loading them twice (~0.5 s of every command).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "gears/core/thread_env.hpp"
#include "program_for.hpp"

int main(int, char** argv) {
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
