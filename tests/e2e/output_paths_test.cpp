/// @file
/// @brief Output files are checked when the command line is parsed: a missing folder or a wrong
/// extension stops a command before it loads anything, rather than after minutes of work.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

struct OutputCase {
  std::string args;     ///< the command line, with OUT for the output file
  std::string good;     ///< an output name the command accepts
  std::string bad_ext;  ///< one it refuses for its extension
};

std::string with_output(const std::string& args, const std::string& out) {
  std::string s = args;
  s.replace(s.find("OUT"), 3, "'" + out + "'");
  return s;
}

TEST(OutputPaths, AMissingFolderOrWrongExtensionStopsTheCommandBeforeAnyWork) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const gears::test::ScratchDir dir;
  gears::test::write_text(dir.file("any.npz"), "not read");
  const std::string any = "'" + dir.file("any.npz") + "'";
  const std::vector<OutputCase> cases = {
      {"grasp --kind sphere --size 0.07 --count 1 -o OUT", "g.npz", "g.obj"},
      {"synthesize " + any + " -o OUT", "s.npz", "s.glb"},
      {"synthesize " + any + " -o '" + dir.file("s.npz") + "' --glb OUT", "s.glb", "s.gltf"},
      {"export " + any + " -o OUT", "e.glb", "e.gltf"},
      {"export " + any + " -o OUT", "e.bvh", "e.fbx"},
      {"render '" + dir.file("x.glb") + "' -o OUT", "r.png", "r.jpg"},
      {"hand make -o OUT", "h.npz", "h.json"},
      {"hand fit " + any + " -o OUT", "f.npz", "f.obj"},
      {"hand pose " + any + " -o OUT", "p.ply", "p.stl"},
  };
  gears::test::write_text(dir.file("x.glb"), "not read");
  for (const OutputCase& c : cases) {
    const std::string missing = (dir.path() / "no-such-folder" / c.good).string();
    const gears::test::CliRun run = gears::test::run_gears_cli(dir, with_output(c.args, missing));
    EXPECT_EQ(run.code, 2) << c.args << '\n' << run.err;
    EXPECT_NE(run.err.find("no-such-folder' does not exist; create it first"), std::string::npos)
        << c.args << '\n'
        << run.err;
    // Refused while parsing: nothing was loaded, so nothing was logged.
    EXPECT_EQ(run.err.find("[info]"), std::string::npos) << c.args << '\n' << run.err;
    EXPECT_EQ(run.out, "") << c.args;

    const gears::test::CliRun ext =
        gears::test::run_gears_cli(dir, with_output(c.args, dir.file(c.bad_ext)));
    EXPECT_EQ(ext.code, 2) << c.args << '\n' << ext.err;
    EXPECT_NE(ext.err.find("must end in"), std::string::npos) << c.args << '\n' << ext.err;
    EXPECT_FALSE(fs::exists(dir.file(c.bad_ext))) << c.args;
  }
}

}  // namespace
