/// @file
/// @brief What the command line says to a user who mistypes: an unknown command gets the nearest
/// one, a number out of range its bound in words, an input of the wrong kind what to give
/// instead, and a misspelt task key the key it meant; the global flags work after the command.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

class CommandLine : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  }
  /// Runs gears ARGS, which must fail with exit code 2 and say `expected` on stderr.
  void expect_refused(const std::string& args, const std::string& expected) const {
    const gears::test::CliRun r = gears::test::run_gears_cli(m_dir, args);
    EXPECT_EQ(r.code, 2) << args << '\n' << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << '\n' << r.err;
  }
  std::string file(const std::string& name) const { return m_dir.file(name); }
  gears::test::ScratchDir m_dir;
};

TEST_F(CommandLine, AnUnknownCommandGetsTheNearestOne) {
  expect_refused("synthesise task.json -o out.npz",
                 "unknown command 'synthesise' (did you mean 'synthesize'?)");
  expect_refused("hand fitt j.npz -o f.npz", "unknown command 'fitt' (did you mean 'fit'?)");
  expect_refused("hand bogus", "unknown command 'bogus'; `gears hand --help` lists the commands");
}

TEST_F(CommandLine, TheGlobalFlagsWorkAfterTheCommandToo) {
  gears::test::write_text(file("t.json"), "{}");
  // -q after the command is taken (not "argument was not expected"), and the command runs.
  const gears::test::CliRun r =
      gears::test::run_gears_cli(m_dir, "info -q '" + file("t.json") + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("t.json"), std::string::npos) << r.out;
}

TEST_F(CommandLine, ANumberOutOfRangeNamesItsBound) {
  expect_refused("grasp --kind mug --threads 0 -o '" + file("g.npz") + "'",
                 "--threads: must be positive, got 0");
  expect_refused("grasp --kind mug --count -1 -o '" + file("g.npz") + "'",
                 "--count: must be 0 or more, got -1");
  expect_refused("synthesize t.json -o '" + file("s.npz") + "' --penetration-weight nan",
                 "'nan' is not a finite number");
  expect_refused("eval --data d --frame-step 0 -o '" + file("r") + "'",
                 "--frame-step: must be at least 1, got 0");
  EXPECT_FALSE(fs::exists(file("r")));  // refused before the report folder was made
  expect_refused("make-data --objects 2 --reach-speed 0 -o '" + file("d") + "'",
                 "--reach-speed: must be positive, got 0");
  expect_refused("synthesize t.json -o '" + file("s.npz") + "' --rig", "--rig requires --glb");
}

TEST_F(CommandLine, AnOutputOfTheWrongKindIsRefusedBeforeAnyWork) {
  fs::create_directories(file("folder.npz"));
  gears::test::write_text(file("a.file"), "x");
  expect_refused("synthesize t.json -o '" + file("folder.npz") + "'",
                 "it is a folder; give a file name");
  expect_refused("eval --data d -o '" + file("a.file") + "'",
                 "is a file, and this output is a folder");
  expect_refused("train --data d -o '" + file("a.file") + "'",
                 "is a file, and this output is a folder");
  expect_refused("eval --data d -o '" + file("a.file") + "/report'",
                 "'" + file("a.file") + "' is a file");
  expect_refused("synthesize t.json -o '" + file("a.file") + "/s.npz'",
                 "'" + file("a.file") + "' is a file, not a folder");
}

TEST_F(CommandLine, TheViewerTakesAGlbAndNothingElse) {
  gears::test::write_text(file("hand.npz"), "PK");
  expect_refused("view '" + file("hand.npz") + "' --seconds 1",
                 "is not a .glb file; write one with `gears export SEQ.npz -o OUT.glb`");
  expect_refused("render '" + file("hand.npz") + "' -o '" + file("r.png") + "'",
                 "is not a .glb file");
  expect_refused("view '" + m_dir.path().string() + "'", "is a folder, not a file");
  expect_refused("view '" + file("missing.glb") + "'", "does not exist");
  gears::test::write_text(file("junk.glb"), "not a glTF");
  expect_refused("view '" + file("junk.glb") + "' --seconds 1", "not a binary glTF");
}

TEST_F(CommandLine, AMisspeltTaskKeyIsNamedWithTheKeyItMeant) {
  gears::test::write_text(file("t.json"),
                          R"({"fsp": 30, "obj_mesh": "m.obj", "obj_transl": [[0, 0, 0]],
                              "obj_orient": [[0, 0, 0]], "wrist_pos": [[0, 0, 0.1]],
                              "wrist_orient": [[0, 0, 0]]})");
  expect_refused("synthesize '" + file("t.json") + "' -o '" + file("s.npz") + "'",
                 "unknown key 'fsp' (did you mean 'fps'?)");
  gears::test::write_text(file("n.json"), R"({"wrist_pos": [[0, NaN, 0]]})");
  expect_refused("synthesize '" + file("n.json") + "' -o '" + file("s.npz") + "'",
                 "JSON has no NaN or Infinity");
  gears::test::write_text(file("z.json"),
                          R"({"obj_mesh": "m.obj", "obj_transl": [[0, 0, 0]],
                              "obj_orient": [[0, 0, 0]], "wrist_pos": [[0, null, 0.1]],
                              "wrist_orient": [[0, 0, 0]]})");
  expect_refused("synthesize '" + file("z.json") + "' -o '" + file("s.npz") + "'",
                 "key 'wrist_pos[0][1]' must be a number, got null");
  gears::test::write_text(file("far.json"),
                          R"({"obj_mesh": "m.obj", "obj_transl": [[0, 0, 0]],
                              "obj_orient": [[0, 0, 0]], "wrist_pos": [[1e20, 0, 0.1]],
                              "wrist_orient": [[0, 0, 0]]})");
  expect_refused("synthesize '" + file("far.json") + "' -o '" + file("s.npz") + "'",
                 "key 'wrist_pos' has a coordinate of 1e+20 m at frame 0");
  gears::test::write_text(file("big.json"), R"({"wrist_pos": [[0, 1e400, 0]]})");
  expect_refused("synthesize '" + file("big.json") + "' -o '" + file("s.npz") + "'",
                 "numbers must fit a double");
  expect_refused("synthesize '" + file("far.txt") + "' -o '" + file("s.npz") + "'",
                 "a task is a sequence .npz, a .json with the same keys, or an animated .glb");
}

}  // namespace
