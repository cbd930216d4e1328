/// @file
/// @brief `gears stream` end to end: a reach task's frames piped in as JSON lines come out as
/// the offline synthesis's joints (fitting off), one line per frame; with fitting, the hand's
/// parameters per frame, and --record keeps the stream; a bad line stops the stream naming the
/// line and the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

// The task's frames as stream input, the object keys only where the object moves.
const char* kFrames = R"PY(
import json, sys
t = json.load(open(sys.argv[1]))
with open(sys.argv[2], 'w') as f:
    for k in range(len(t['wrist_pos'])):
        d = {'wrist_pos': t['wrist_pos'][k], 'wrist_orient': t['wrist_orient'][k]}
        if k == 0 or t['obj_transl'][k] != t['obj_transl'][k - 1] or t['obj_orient'][k] != t['obj_orient'][k - 1]:
            d['obj_transl'] = t['obj_transl'][k]
            d['obj_orient'] = t['obj_orient'][k]
        f.write(json.dumps(d) + '\n')
)PY";

// The stream's output beside an offline synthesis: lines, frames in order, the largest joint
// difference (m), and whether every line has the hand's parameters.
const char* kCompare = R"PY(
import json, sys
import numpy as np
L = [json.loads(l) for l in open(sys.argv[1])]
J = np.array([l['joints'] for l in L])
o = np.load(sys.argv[2])['joints'].reshape(-1, 21, 3)
ordered = [l['frame'] for l in L] == list(range(len(L)))
hands = all(len(l.get('hand_pose', [])) == 45 and np.isfinite(l['hand_pose']).all() for l in L)
print(len(L), int(ordered), np.abs(J - o).max() if J.shape == o.shape else 1.0, int(hands))
)PY";

class Stream : public ::testing::Test {
 protected:
  void SetUp() override {
    GEARS_REQUIRE_NUMPY();
    if (!fs::exists(fs::path(GEARS_SOURCE_DIR) / "assets" / "models" / "gears-cpu-small.ckpt"))
      GTEST_SKIP() << "no shipped model";
    gears("grasp --kind bottle --size 0.2 --count 0 -o '" + file("bottle.npz") + "'");
    run("/usr/bin/python3 '" +
        (fs::path(GEARS_SOURCE_DIR) / "examples" / "reach_task.py").string() + "' '" +
        file("bottle.obj") + "' -o '" + file("task.json") + "'");
    python(kFrames, "'" + file("task.json") + "' '" + file("frames.jsonl") + "'");
  }
  gears::test::CliRun run(const std::string& cmd, int code = 0) const {
    const gears::test::CliRun r = gears::test::run_captured(m_dir, cmd);
    EXPECT_EQ(r.code, code) << cmd << "\n" << r.out << r.err;
    return r;
  }
  gears::test::CliRun gears(const std::string& args, int code = 0) const {
    return run("'" + std::string(GEARS_CLI) + "' " + args, code);
  }
  gears::test::CliRun python(const char* script, const std::string& args) const {
    gears::test::write_text(file("script.py"), script);
    return run("/usr/bin/python3 '" + file("script.py") + "' " + args);
  }
  std::string file(const std::string& name) const { return m_dir.file(name); }

  /// gears stream ARGS on the task's frames, its stdout in out.jsonl; and the offline
  /// synthesis (fitting off) in offline.npz to compare with.
  void stream(const std::string& args) const {
    gears("synthesize '" + file("task.json") + "' -o '" + file("offline.npz") + "' --no-fit");
    gears::test::write_text(file("out.jsonl"), gears("stream --mesh '" + file("bottle.obj") + "' " +
                                                     args + " < '" + file("frames.jsonl") + "'")
                                                   .out);
  }
  struct Comparison {
    int lines = 0;
    bool ordered = false, hands = false;
    double largest = 1.0;  ///< m
  };
  /// out.jsonl against the sequence `npz`.
  Comparison compare(const std::string& npz) const {
    std::istringstream in(python(kCompare, "'" + file("out.jsonl") + "' '" + file(npz) + "'").out);
    Comparison c;
    int ordered = 0, hands = 0;
    EXPECT_TRUE(in >> c.lines >> ordered >> c.largest >> hands);
    c.ordered = ordered == 1;
    c.hands = hands == 1;
    return c;
  }

 private:
  gears::test::ScratchDir m_dir;
};

TEST_F(Stream, PipedFramesComeOutAsTheOfflineSynthesis) {
  stream("--no-fit --lookahead -1");  // all the future the features read: exact
  const Comparison c = compare("offline.npz");
  EXPECT_EQ(c.lines, 60);
  EXPECT_TRUE(c.ordered);
  EXPECT_LT(c.largest, 1e-5);  // measured 7e-8: the same windows, blended alike
  EXPECT_FALSE(c.hands);       // --no-fit: joints only
}

TEST_F(Stream, WithFittingEveryFrameHasTheHand) {
  stream("--record '" + file("rec.npz") + "'");
  const Comparison c = compare("offline.npz");
  EXPECT_EQ(c.lines, 60);
  EXPECT_TRUE(c.ordered);
  EXPECT_TRUE(c.hands);
  EXPECT_LT(c.largest, 0.02);  // fitted joints stay near the networks' (chunks fitted alone)
  // --record: the whole stream as a sequence, the lines' joints, which gears export can show.
  EXPECT_LT(compare("rec.npz").largest, 1e-6);  // the lines have a float's 7 digits
  gears("export '" + file("rec.npz") + "' -o '" + file("rec.glb") + "'");
}

TEST_F(Stream, ThePythonClientOfTheExamplesGetsEveryFrameWithinTheLatency) {
  const gears::test::CliRun r =
      run("/usr/bin/python3 '" +
          (fs::path(GEARS_SOURCE_DIR) / "examples" / "stream_client.py").string() + "' '" +
          file("task.json") + "' --gears '" + GEARS_CLI + "' --no-fit");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      r.out, m,
      std::regex(
          R"((\d+) frames answered while streaming \(the largest delay (\d+) frames\), (\d+) at the end)")))
      << r.out;
  EXPECT_EQ(std::stoi(m[1]) + std::stoi(m[3]), 60);
  EXPECT_GE(std::stoi(m[1]), 1);   // some frames come back before the input ends
  EXPECT_LE(std::stoi(m[2]), 30);  // a window and no look-ahead (measured 29)
}

TEST_F(Stream, NoLookaheadAnswersSoonerAndStaysCloseToOffline) {
  stream("--no-fit");  // --lookahead 0
  const Comparison c = compare("offline.npz");
  EXPECT_EQ(c.lines, 60);
  EXPECT_GT(c.largest, 1e-6);  // not the offline joints: the features lack the future
  EXPECT_LT(c.largest, 0.03);
}

TEST_F(Stream, ABadLineStopsTheStreamNamingIt) {
  gears::test::write_text(file("bad.jsonl"),
                          "{\"wrist_pos\": [0, 0, 0], \"wrist_orient\": [0, 0, 0]}\n"
                          "{\"wrist_pos\": [0, 0], \"wrist_orient\": [0, 0, 0]}\n");
  const gears::test::CliRun r =
      gears("stream --mesh '" + file("bottle.obj") + "' < '" + file("bad.jsonl") + "'", 2);
  EXPECT_NE(r.err.find("stdin line 2: key 'wrist_pos' must be 3 numbers"), std::string::npos)
      << r.err;
}

}  // namespace
