/// @file
/// @brief The `gears` launcher: it starts `gears-main` beside it with the thread pools'
/// environment set (unless the caller set it) and the command line as given.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

TEST(Launcher, StartsTheProgramBesideItWithTheThreadPoolEnvironment) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const gears::test::ScratchDir dir;
  // A copy of the launcher beside a stand-in for the program that prints what it was given.
  const fs::path launcher = dir.path() / "gears";
  fs::copy_file(GEARS_CLI, launcher);
  const fs::path program = dir.path() / "gears-main";
  gears::test::write_text(program.string(),
                          "#!/bin/sh\n"
                          "echo \"args=$*\"\n"
                          "echo \"omp=${OMP_WAIT_POLICY:-unset} blas=${OPENBLAS_NUM_THREADS:-unset}"
                          " spin=${GOMP_SPINCOUNT:-unset}\"\n"
                          "exit 7\n");
  fs::permissions(program, fs::perms::owner_all);

  const std::string run = "env -u OMP_WAIT_POLICY -u OPENBLAS_NUM_THREADS -u GOMP_SPINCOUNT ";
  const gears::test::CliRun plain =
      gears::test::run_captured(dir, run + "'" + launcher.string() + "' eval --split 'a b'");
  EXPECT_EQ(plain.code, 7);  // the program's own exit code
  EXPECT_EQ(plain.out, "args=eval --split a b\nomp=PASSIVE blas=1 spin=unset\n") << plain.err;

  // A caller's own choice is kept: GOMP_SPINCOUNT is a wait policy too.
  const gears::test::CliRun chosen = gears::test::run_captured(
      dir, run + "GOMP_SPINCOUNT=1000 OPENBLAS_NUM_THREADS=2 '" + launcher.string() + "' info");
  EXPECT_EQ(chosen.out, "args=info\nomp=unset blas=2 spin=1000\n") << chosen.err;

  fs::remove(program);
  const gears::test::CliRun missing =
      gears::test::run_captured(dir, "'" + launcher.string() + "' --help");
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.err.find("gears-main"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("scripts/build"), std::string::npos) << missing.err;
}

}  // namespace
