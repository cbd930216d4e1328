/// @file
/// @brief The gears command line: subcommands are registered from their own files.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/thread_env.hpp"

int main(int argc, char** argv) {
  // Run through the `gears` launcher the environment is set already and this does nothing;
  // run directly, the program restarts once with it (core/thread_env.hpp says why).
  gears::restart_with_quiet_thread_pools(argv);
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

  app.fallthrough();  // -q and -v after the subcommand too (gears synthesize -q ...)
  gears::cli::add_registered_commands(app);

  return gears::run_reporting_errors([&] {
    gears::cli::check_command_words(app, argc, argv);
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      // --help and --version exit 0; a bad command line exits 2, like bad input (CLI11's own
      // codes, 105 for a failed check and so on, would tell a script nothing more).
      return app.exit(e) == 0 ? 0 : 2;
    }
    return 0;
  });
}
