/// @file
/// @brief README's "Your own scene", end to end: a procedural bottle's mesh (and a real scan),
/// the JSON task that examples/reach_task.py writes for it, and `gears synthesize` on that task.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

// At the last frame (held and lifted), each fingertip's distance to the bottle's surface: its
// distance from the bottle's axis less the 2.5 cm radius. Prints the five distances, in m.
const char* kTipDistances = R"PY(
import numpy as np, sys
z = np.load(sys.argv[1])
tips = z['joints'].reshape(-1, 21, 3)[-1, 16:21] - z['obj_transl'][-1]
print(' '.join('%.4f' % d for d in np.hypot(tips[:, 0], tips[:, 1]) - 0.025))
)PY";

TEST(ExampleTask, TheReachTaskOfTheReadmeGraspsTheBottleWithEitherHand) {
  GEARS_REQUIRE_NUMPY();
  const fs::path src(GEARS_SOURCE_DIR);
  if (!fs::exists(src / "assets" / "models" / "gears-cpu-small.ckpt"))
    GTEST_SKIP() << "no shipped model";
  const gears::test::ScratchDir dir;
  const std::string cli = "'" + std::string(GEARS_CLI) + "' ";
  const auto run = [&](const std::string& cmd) {
    const gears::test::CliRun r = gears::test::run_captured(dir, cmd);
    EXPECT_EQ(r.code, 0) << cmd << "\n" << r.out << r.err;
    return r;
  };
  run(cli + "grasp --kind bottle --size 0.2 --count 0 -o '" + dir.file("bottle.npz") + "'");
  gears::test::write_text(dir.file("tips.py"), kTipDistances);
  for (const std::string side : {"right", "left"}) {
    SCOPED_TRACE(side);
    const std::string task = dir.file(side + ".json"), hand = dir.file(side + ".npz");
    run("/usr/bin/python3 '" + (src / "examples" / "reach_task.py").string() + "' '" +
        dir.file("bottle.obj") + "' -o '" + task + "' --side " + side);
    const gears::test::CliRun synth = run(cli + "synthesize '" + task + "' -o '" + hand + "'");
    ASSERT_FALSE(HasFailure());
    // The reach starts 25 cm away, out of reach; the hand is within reach for most of the clip.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(synth.err, m, std::regex(R"((\d+) of 60 frames out of reach)")))
        << synth.err;
    EXPECT_GE(std::stoi(m[1]), 1);
    EXPECT_LE(std::stoi(m[1]), 20);

    const gears::test::CliRun tips =
        run("/usr/bin/python3 '" + dir.file("tips.py") + "' '" + hand + "'");
    std::istringstream in(tips.out);
    int near = 0;
    for (int f = 0; f < 5; ++f) {
      double d = 1;
      ASSERT_TRUE(in >> d) << tips.out;
      EXPECT_GT(d, -0.006) << "fingertip " << f << " deep inside the bottle";
      EXPECT_LT(d, 0.04) << "fingertip " << f << " far from the bottle";
      near += d < 0.025;
    }
    EXPECT_GE(near, 3) << tips.out;  // a wrap: most fingertips on or near the surface
  }
}

// At the last frame, each fingertip's distance to the nearest vertex of the .obj mesh, moved by
// the task's obj_transl (the scan is dense: 16k faces). Prints the five distances, in m.
const char* kTipToScan = R"PY(
import json, sys
import numpy as np
z = np.load(sys.argv[1])
move = np.array(json.load(open(sys.argv[2]))['obj_transl'][-1])
V = np.array([l.split()[1:4] for l in open(sys.argv[3]) if l.startswith('v ')], float) + move
tips = z['joints'].reshape(-1, 21, 3)[-1, 16:21]
print(' '.join('%.4f' % d for d in np.sqrt(((tips[:, None] - V[None]) ** 2).sum(-1)).min(1)))
)PY";

TEST(ExampleTask, TheReachTaskWrapsTheHandRoundARealScan) {
  // YCB's mustard bottle: not centred on its axis, radius read from the scan (3.2 cm at 7.7 cm).
  GEARS_REQUIRE_NUMPY();
  const fs::path src(GEARS_SOURCE_DIR);
  const std::string scan = gears::test::ycb_mesh("006_mustard_bottle");
  if (scan.empty()) GTEST_SKIP() << "YCB data not found under " << gears::test::shared_dir();
  if (!fs::exists(src / "assets" / "models" / "gears-cpu-small.ckpt"))
    GTEST_SKIP() << "no shipped model";
  const gears::test::ScratchDir dir;
  const auto run = [&](const std::string& cmd) {
    const gears::test::CliRun r = gears::test::run_captured(dir, cmd);
    EXPECT_EQ(r.code, 0) << cmd << "\n" << r.out << r.err;
    return r;
  };
  const std::string task = dir.file("task.json"), hand = dir.file("hand.npz");
  const gears::test::CliRun made =
      run("/usr/bin/python3 '" + (src / "examples" / "reach_task.py").string() + "' '" + scan +
          "' -o '" + task + "'");
  EXPECT_NE(made.out.find("radius is 3.2 cm"), std::string::npos) << made.out;
  run("'" + std::string(GEARS_CLI) + "' synthesize '" + task + "' -o '" + hand + "'");
  gears::test::write_text(dir.file("tips.py"), kTipToScan);
  const gears::test::CliRun tips = run("/usr/bin/python3 '" + dir.file("tips.py") + "' '" + hand +
                                       "' '" + task + "' '" + scan + "'");
  ASSERT_FALSE(HasFailure());
  std::istringstream in(tips.out);
  int near = 0;
  for (int f = 0; f < 5; ++f) {
    double d = 1;
    ASSERT_TRUE(in >> d) << tips.out;
    EXPECT_LT(d, 0.04) << "fingertip " << f << " far from the scan";
    near += d < 0.015;
  }
  EXPECT_GE(near, 3) << tips.out;  // measured: 0.8, 0.7, 1.9, 0.2, 1.3 cm
}

}  // namespace
