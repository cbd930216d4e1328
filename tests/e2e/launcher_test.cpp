/// @file
/// @brief The `gears` launcher: it starts `gears-main` (or, for the commands that need no
/// LibTorch, `gears-light`) beside it with the thread pools' environment set (unless the caller
/// set it) and the command line as given.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

/// A stand-in for one of the programs the launcher starts: prints its name and arguments.
void write_stand_in(const fs::path& program) {
  gears::test::write_text(program.string(),
                          "#!/bin/sh\necho \"" + program.filename().string() + " $*\"\n");
  fs::permissions(program, fs::perms::owner_all);
}

TEST(Launcher, StartsTheLightProgramForTheCommandsThatNeedNoLibTorch) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const gears::test::ScratchDir dir;
  const fs::path launcher = dir.path() / "gears";
  fs::copy_file(GEARS_CLI, launcher);
  write_stand_in(dir.path() / "gears-main");
  write_stand_in(dir.path() / "gears-light");
  const auto started = [&](const std::string& args) {
    return gears::test::run_captured(dir, "'" + launcher.string() + "' " + args).out;
  };
  const std::pair<const char*, const char*> cases[] = {
      {"info a.npz", "gears-light"},
      {"-q export s.npz -o s.glb", "gears-light"},
      {"view --help", "gears-light"},
      {"--verbose render x.glb", "gears-light"},
      {"hand pose h.npz", "gears-light"},
      {"hand make -o h.npz", "gears-light"},
      // The rest, and anything the light program would not know all of, goes to gears-main.
      {"hand fit j.npz", "gears-main"},
      {"hand --help", "gears-main"},
      {"--help extra", "gears-main"},
      {"", "gears-main"},
      {"synthesize t.npz -o o.npz", "gears-main"},
      {"--bogus info", "gears-main"},
  };
  for (const auto& [args, program] : cases)
    EXPECT_EQ(started(args), std::string(program) + " " + args + "\n") << args;

  // gears-light holds every command the launcher sends it (its sources are listed apart from
  // program_for.hpp, in apps/gears/CMakeLists.txt): each one's own help, not the program's
  // (which an unknown command with --help would print).
  const fs::path light = fs::path(GEARS_CLI).parent_path() / "gears-light";
  for (const std::string command : {"export", "info", "render", "view", "hand make", "hand pose"}) {
    const gears::test::CliRun help =
        gears::test::run_captured(dir, "'" + light.string() + "' " + command + " --help");
    EXPECT_EQ(help.code, 0) << command << ": " << help.err;
    EXPECT_NE(help.out.find("gears-light " + command + " [OPTIONS]"), std::string::npos)
        << command << ": " << help.out;
  }
}

TEST(Launcher, PrintsTheProgramHelpItselfAsGearsMainWould) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const gears::test::ScratchDir dir;
  const fs::path main_program = fs::path(GEARS_CLI).parent_path() / "gears-main";
  const gears::test::CliRun main_help =
      gears::test::run_captured(dir, "'" + main_program.string() + "' --help");
  ASSERT_EQ(main_help.code, 0) << main_help.err;
  // A copy of the launcher beside stand-ins that would answer instead if it started them.
  const fs::path launcher = dir.path() / "gears";
  fs::copy_file(GEARS_CLI, launcher);
  write_stand_in(dir.path() / "gears-main");
  write_stand_in(dir.path() / "gears-light");
  std::string expected = main_help.out;
  const std::string name = main_program.string();
  ASSERT_NE(expected.find("Usage: " + name + " [OPTIONS]"), std::string::npos) << expected;
  for (size_t at = expected.find(name); at != std::string::npos;
       at = expected.find(name, at + launcher.string().size()))
    expected.replace(at, name.size(), launcher.string());
  for (const std::string args : {"--help", "-h", "-q --help"}) {
    const gears::test::CliRun help =
        gears::test::run_captured(dir, "'" + launcher.string() + "' " + args);
    EXPECT_EQ(help.code, 0) << args;
    EXPECT_EQ(help.out, expected) << args;
  }
  EXPECT_NE(expected.find("synthesize"), std::string::npos) << expected;
}

TEST(Launcher, TheLightProgramDoesNotLoadLibTorch) {
  const fs::path light = fs::path(GEARS_CLI).parent_path() / "gears-light";
  if (!fs::exists(light)) GTEST_SKIP() << "gears CLI not built";
  const gears::test::ScratchDir dir;
  const gears::test::CliRun libs = gears::test::run_captured(dir, "ldd '" + light.string() + "'");
  ASSERT_EQ(libs.code, 0) << libs.err;
  EXPECT_NE(libs.out.find("libembree"), std::string::npos) << libs.out;  // ldd did list it
  EXPECT_EQ(libs.out.find("libtorch"), std::string::npos) << libs.out;
  EXPECT_EQ(libs.out.find("libc10"), std::string::npos) << libs.out;
}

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
      dir, run + "GOMP_SPINCOUNT=1000 OPENBLAS_NUM_THREADS=2 '" + launcher.string() + "' train");
  EXPECT_EQ(chosen.out, "args=train\nomp=unset blas=2 spin=1000\n") << chosen.err;

  fs::remove(program);
  const gears::test::CliRun missing =
      gears::test::run_captured(dir, "'" + launcher.string() + "' train");
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.err.find("gears-main"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("scripts/build"), std::string::npos) << missing.err;
}

}  // namespace
