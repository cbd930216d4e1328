/// @file
/// @brief gears beside Blender, where Blender is installed (skipped otherwise; Debian: apt-get
/// install blender): Blender's BVH importer puts the joints of `gears export -o X.bvh` where
/// gears puts them, and a rig that Blender imports, moves and exports again comes back through
/// `gears task` moved, with its wrist's orientation.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

// Largest distance (m) between Blender's bone heads (bvh_joints.py's JSON) and gears' 16 skinned
// joints (gears hand pose) over the clip's frames.
const char* kBvhDistance = R"PY(
import json, sys
import numpy as np
names = ['wrist', 'index1', 'index2', 'index3', 'middle1', 'middle2', 'middle3', 'pinky1',
         'pinky2', 'pinky3', 'ring1', 'ring2', 'ring3', 'thumb1', 'thumb2', 'thumb3']
J = np.load(sys.argv[1])['joints'].reshape(-1, 21, 3)
b = json.load(open(sys.argv[2]))
print(max(np.linalg.norm(np.array(b[str(t + 1)][n]) - J[t, k])
          for t in range(len(J)) for k, n in enumerate(names)))
)PY";

// The task gears reads from Blender's re-export against the clip it came from, moved by dx:
// the largest position difference (m) and the largest wrist turn between them (rad).
const char* kTaskDistance = R"PY(
import sys
import numpy as np
def R(aa):
    a = np.linalg.norm(aa)
    if a < 1e-12: return np.eye(3)
    k = aa / a; K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
t, s, dx = np.load(sys.argv[1]), np.load(sys.argv[2]), np.array([float(sys.argv[3]), 0, 0])
d = max(np.abs(t[k] - s[k] - dx).max() for k in ('wrist_pos', 'obj_transl'))
turn = max(np.arccos(np.clip((np.trace(R(a).T @ R(b)) - 1) / 2, -1, 1))
           for a, b in zip(t['wrist_orient'], s['wrist_orient']))
print(len(t['wrist_pos']), d, turn)
)PY";

class Blender : public ::testing::Test {
 protected:
  void SetUp() override {
    GEARS_REQUIRE_NUMPY();
    if (std::system("command -v blender > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "Blender is not installed";
  }
  gears::test::CliRun run(const std::string& cmd) const {
    const gears::test::CliRun r = gears::test::run_captured(m_dir, cmd);
    EXPECT_EQ(r.code, 0) << cmd << "\n" << r.out << r.err;
    return r;
  }
  gears::test::CliRun gears(const std::string& args) const {
    return run("'" + std::string(GEARS_CLI) + "' -q " + args);
  }
  gears::test::CliRun blender(const std::string& script, const std::string& args) const {
    return run("blender -b --python '" +
               (fs::path(GEARS_SOURCE_DIR) / "tools" / "blender" / script).string() + "' -- " +
               args);
  }
  gears::test::CliRun python(const char* script, const std::string& args) const {
    gears::test::write_text(file("check.py"), script);
    return run("/usr/bin/python3 '" + file("check.py") + "' " + args);
  }
  std::string file(const std::string& name) const { return m_dir.file(name); }
  static std::string source() {
    return (fs::path(GEARS_SOURCE_DIR) / "tests" / "hand" / "data" / "blender_reexport_source.npz")
        .string();
  }

 private:
  gears::test::ScratchDir m_dir;
};

TEST_F(Blender, ItsBvhImporterPutsTheJointsWhereGearsDoes) {
  gears("export '" + source() + "' -o '" + file("clip.bvh") + "'");
  gears("hand pose '" + source() + "' -o '" + file("posed.npz") + "'");
  blender("bvh_joints.py", "'" + file("clip.bvh") + "' '" + file("blender.json") + "'");
  ASSERT_FALSE(HasFailure());
  std::istringstream in(
      python(kBvhDistance, "'" + file("posed.npz") + "' '" + file("blender.json") + "'").out);
  double d = 1.0;
  EXPECT_TRUE(in >> d);
  EXPECT_LT(d, 1e-6);  // measured 5.5e-8 m
}

TEST_F(Blender, ARigItMovesComesBackThroughGearsTask) {
  gears("export '" + source() + "' -o '" + file("rig.glb") + "' --rig --no-joints --no-figures");
  blender("reexport.py", "'" + file("rig.glb") + "' '" + file("moved.glb") + "' 0.03");
  gears("task '" + file("moved.glb") + "' -o '" + file("task.npz") + "'");
  ASSERT_FALSE(HasFailure());
  std::istringstream in(
      python(kTaskDistance, "'" + file("task.npz") + "' '" + source() + "' 0.03").out);
  int frames = 0;
  double d = 1.0, turn = 1.0;
  EXPECT_TRUE(in >> frames >> d >> turn);
  EXPECT_EQ(frames, 6);
  EXPECT_LT(d, 1e-5);
  EXPECT_LT(turn, 0.005);  // the palm fit with the mean shape: measured 0.08°
}

}  // namespace
