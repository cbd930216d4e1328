/// @file
/// @brief The gears command line: subcommands are registered from their own files.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"

namespace {

/// LibTorch's OpenMP threads spin-wait by default; on a busy 2-core machine that spinning took
/// ~70 % of the time (a paper-size window 3.4 s → 0.34 s with passive waiting). libgomp reads
/// OMP_WAIT_POLICY only when it loads, before main, so set it and start again once.
void ensure_passive_openmp(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
  execv("/proc/self/exe", argv);  // returns only on failure: then carry on as we are
}

}  // namespace

int main(int argc, char** argv) {
  ensure_passive_openmp(argv);
  CLI::App app{"gears: local geometry-aware hand-object interaction synthesis (GEARS, CVPR 2024)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gears 0.1.0");
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print warnings and errors only; no progress bars");
  app.add_flag("-v,--verbose", verbose, "Print debug messages");
  app.parse_complete_callback([&] {
    if (verbose) gears::set_log_level(gears::LogLevel::kDebug);
    gears::set_quiet(quiet);
  });

  gears::cli::add_registered_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const gears::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
