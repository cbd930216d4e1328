/// @file
/// @brief `cmake --install`: the installed programs run from DIR/bin and read DIR/share/gears.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

TEST(Install, TheInstalledProgramsReadTheirOwnShareFolder) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const gears::test::ScratchDir dir;
  const fs::path prefix = dir.path() / "prefix";
  const gears::test::CliRun install =
      gears::test::run_captured(dir, std::string("'") + GEARS_CMAKE + "' --install '" +
                                         GEARS_BINARY_DIR + "' --prefix '" + prefix.string() + "'");
  ASSERT_EQ(install.code, 0) << install.out << install.err;
  const std::string gears = (prefix / "bin" / "gears").string();
  for (const char* program : {"gears", "gears-main", "gears-light"})
    EXPECT_TRUE(fs::exists(prefix / "bin" / program)) << program;
  const fs::path share = prefix / "share" / "gears";
  ASSERT_TRUE(fs::exists(share / "assets" / "hands" / "open_right.npz"));

  // The launcher starts the installed programs beside it (info: gears-light).
  const gears::test::CliRun info = gears::test::run_captured(
      dir,
      "'" + gears + "' info '" + (share / "assets/models/gears-cpu-small.ckpt").string() + "'");
  EXPECT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("config 'cpu-small'"), std::string::npos) << info.out;

  // `train --config NAME` looks the name up in the installed configs, not the source tree's:
  // without its copy there the error names the installed path.
  fs::remove(share / "configs" / "cpu-small.json");
  const gears::test::CliRun train =
      gears::test::run_captured(dir, "'" + gears + "' train --config cpu-small --data '" +
                                         dir.file("none") + "' -o '" + dir.file("run") + "'");
  EXPECT_EQ(train.code, 2) << train.out << train.err;
  EXPECT_NE(train.err.find((share / "configs" / "cpu-small.json").string()), std::string::npos)
      << train.err;
}

}  // namespace
