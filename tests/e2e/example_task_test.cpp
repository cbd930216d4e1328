/// @file
/// @brief README's "Your own scene", end to end: a procedural bottle's mesh (and a real scan),
/// the JSON task that examples/reach_task.py writes for it, and `gears synthesize` on that task.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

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

/// The README's lines in a scratch folder: commands that must succeed, and the five fingertip
/// distances a script prints.
class ExampleTask : public ::testing::Test {
 protected:
  void SetUp() override {
    GEARS_REQUIRE_NUMPY();
    if (!fs::exists(fs::path(GEARS_SOURCE_DIR) / "assets" / "models" / "gears-cpu-small.ckpt"))
      GTEST_SKIP() << "no shipped model";
  }
  /// Runs a shell command that must succeed.
  gears::test::CliRun run(const std::string& cmd) const {
    const gears::test::CliRun r = try_run(cmd);
    EXPECT_EQ(r.code, 0) << cmd << "\n" << r.out << r.err;
    return r;
  }
  gears::test::CliRun gears(const std::string& args) const {
    return run("'" + std::string(GEARS_CLI) + "' " + args);
  }
  /// The command line of examples/reach_task.py MESH -o TASK ARGS.
  static std::string reach_task_command(const std::string& mesh, const std::string& task,
                                        const std::string& args = "") {
    return "/usr/bin/python3 '" +
           (fs::path(GEARS_SOURCE_DIR) / "examples" / "reach_task.py").string() + "' '" + mesh +
           "' -o '" + task + "' " + args;
  }
  /// examples/reach_task.py MESH -o TASK ARGS, which must succeed.
  gears::test::CliRun reach_task(const std::string& mesh, const std::string& task,
                                 const std::string& args = "") const {
    return run(reach_task_command(mesh, task, args));
  }
  /// A shell command that may fail.
  gears::test::CliRun try_run(const std::string& cmd) const {
    return gears::test::run_captured(m_dir, cmd);
  }
  /// The five distances `script` (Python, given `script_args`) prints, in m.
  std::vector<double> tip_distances(const char* script, const std::string& script_args) const {
    gears::test::write_text(file("tips.py"), script);
    const gears::test::CliRun tips =
        run("/usr/bin/python3 '" + file("tips.py") + "' " + script_args);
    std::istringstream in(tips.out);
    std::vector<double> d(5, 1.0);
    for (double& x : d) EXPECT_TRUE(in >> x) << tips.out;
    return d;
  }
  std::string file(const std::string& name) const { return m_dir.file(name); }

 private:
  gears::test::ScratchDir m_dir;
};

TEST_F(ExampleTask, TheReachTaskOfTheReadmeGraspsTheBottleWithEitherHand) {
  gears("grasp --kind bottle --size 0.2 --count 0 -o '" + file("bottle.npz") + "'");
  for (const std::string side : {"right", "left"}) {
    SCOPED_TRACE(side);
    const std::string task = file(side + ".json"), hand = file(side + ".npz");
    reach_task(file("bottle.obj"), task, "--side " + side);
    const gears::test::CliRun synth = gears("synthesize '" + task + "' -o '" + hand + "'");
    ASSERT_FALSE(HasFailure());
    // The reach starts 25 cm away, out of reach; the hand is within reach for most of the clip.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(synth.err, m, std::regex(R"((\d+) of 60 frames out of reach)")))
        << synth.err;
    EXPECT_GE(std::stoi(m[1]), 1);
    EXPECT_LE(std::stoi(m[1]), 20);

    const std::vector<double> d = tip_distances(kTipDistances, "'" + hand + "'");
    ASSERT_FALSE(HasFailure());
    int near = 0;
    for (int f = 0; f < 5; ++f) {
      EXPECT_GT(d[f], -0.006) << "fingertip " << f << " deep inside the bottle";
      EXPECT_LT(d[f], 0.04) << "fingertip " << f << " far from the bottle";
      near += d[f] < 0.025;
    }
    EXPECT_GE(near, 3) << ::testing::PrintToString(d);  // a wrap: most tips on or near the surface
  }
}

// The task a .glb gives back beside the JSON task it was synthesized from: the largest
// difference of wrist_pos, wrist_orient (as rotations), obj_transl and obj_orient, and its side.
const char* kTaskDifference = R"PY(
import json, sys
import numpy as np
t = np.load(sys.argv[1]); j = json.load(open(sys.argv[2]))
def R(aa):
    a = np.linalg.norm(aa)
    if a < 1e-12: return np.eye(3)
    k = aa / a; K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
d = 0.0
for key in ('wrist_pos', 'obj_transl'):
    d = max(d, np.abs(t[key] - np.array(j[key])).max())
for key in ('wrist_orient', 'obj_orient'):
    for a, b in zip(t[key], np.array(j[key])):
        d = max(d, np.abs(R(a) - R(b)).max())
print('%d %.3g %s' % (len(t['wrist_pos']), d, str(t['side'])))
)PY";

TEST_F(ExampleTask, ARigExportedForAnAnimatorComesBackAsItsTask) {
  // The animator's loop: synthesize, export the hand as a rig, edit the wrist and the object in
  // Blender (not here), then gears task / gears synthesize on the edited .glb.
  gears("grasp --kind bottle --size 0.2 --count 0 -o '" + file("bottle.npz") + "'");
  reach_task(file("bottle.obj"), file("left.json"), "--side left");
  gears("synthesize '" + file("left.json") + "' -o '" + file("first.npz") + "' --glb '" +
        file("first.glb") + "' --rig");
  const gears::test::CliRun task =
      gears("task '" + file("first.glb") + "' -o '" + file("again.npz") + "'");
  ASSERT_FALSE(HasFailure());
  EXPECT_NE(task.out.find("gears synthesize"), std::string::npos) << task.out;
  gears::test::write_text(file("diff.py"), kTaskDifference);
  const gears::test::CliRun diff = run("/usr/bin/python3 '" + file("diff.py") + "' '" +
                                       file("again.npz") + "' '" + file("left.json") + "'");
  std::istringstream in(diff.out);
  int frames = 0;
  double largest = 1.0;
  std::string side;
  EXPECT_TRUE(in >> frames >> largest >> side) << diff.out;
  EXPECT_EQ(frames, 60);
  EXPECT_LT(largest, 1e-5);  // float rounding: the glTF stores floats
  EXPECT_EQ(side, "left");   // the rig records it

  // gears synthesize reads the .glb itself; the hand wraps the bottle again.
  gears("synthesize '" + file("first.glb") + "' -o '" + file("second.npz") + "'");
  const std::vector<double> d = tip_distances(kTipDistances, "'" + file("second.npz") + "'");
  ASSERT_FALSE(HasFailure());
  int near = 0;
  for (int f = 0; f < 5; ++f) near += d[f] > -0.006 && d[f] < 0.025;
  EXPECT_GE(near, 3) << ::testing::PrintToString(d);
}

// At the last frame, each fingertip joint's signed distance to the .obj mesh, moved by the
// task's obj_transl: to the nearest vertex (the scan is dense: 16k faces), negative when the
// joint is behind that vertex's normal (area-weighted), i.e. inside the scan. Prints the five
// distances, in m.
const char* kTipToScan = R"PY(
import json, sys
import numpy as np
z = np.load(sys.argv[1])
move = np.array(json.load(open(sys.argv[2]))['obj_transl'][-1])
lines = open(sys.argv[3]).read().splitlines()
V = np.array([l.split()[1:4] for l in lines if l.startswith('v ')], float) + move
F = np.array([[int(w.split('/')[0]) - 1 for w in l.split()[1:4]] for l in lines if l.startswith('f ')])
face_n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
N = np.zeros_like(V)
for k in range(3): np.add.at(N, F[:, k], face_n)
tips = z['joints'].reshape(-1, 21, 3)[-1, 16:21]
d = np.sqrt(((tips[:, None] - V[None]) ** 2).sum(-1))
near = d.argmin(1)
sign = np.sign(((tips - V[near]) * N[near]).sum(1))
print(' '.join('%.4f' % x for x in sign * d.min(1)))
)PY";

TEST_F(ExampleTask, TheReachTaskWrapsTheHandRoundARealScan) {
  // YCB's mustard bottle: not centred on its axis, radius read from the scan (3.2 cm at 7.7 cm).
  const std::string scan = gears::test::ycb_mesh("006_mustard_bottle");
  if (scan.empty()) GTEST_SKIP() << "YCB data not found under " << gears::test::shared_dir();
  const std::string task = file("task.json"), hand = file("hand.npz");
  const gears::test::CliRun made = reach_task(scan, task);
  EXPECT_NE(made.out.find("radius is 3.2 cm"), std::string::npos) << made.out;
  // As the README runs it: with the fit's penetration term, which keeps the thumb and the little
  // finger out of the bottle's flat side (without it they end 8 and 13 mm inside).
  gears("synthesize '" + task + "' -o '" + hand + "' --penetration-weight 1");
  ASSERT_FALSE(HasFailure());
  const std::vector<double> d =
      tip_distances(kTipToScan, "'" + hand + "' '" + task + "' '" + scan + "'");
  ASSERT_FALSE(HasFailure());
  int near = 0;
  for (int f = 0; f < 5; ++f) {
    EXPECT_GT(d[f], -0.002) << "fingertip " << f << " inside the scan";
    EXPECT_LT(d[f], 0.04) << "fingertip " << f << " far from the scan";
    near += d[f] < 0.01;
  }
  EXPECT_GE(near, 3) << ::testing::PrintToString(d);  // measured: 6.8, 6.5, 18.8, 4.6, 0.8 mm
}

TEST_F(ExampleTask, TheReachTaskReadsACoarseMeshAndRefusesWhatIsNotOne) {
  // An 8-vertex box, 6 cm deep and 20 cm tall: no vertex lies near the 8 cm grasp height, so the
  // cross-section comes from its edges.
  gears::test::write_text(file("box.obj"),
                          "v -0.04 -0.03 0\nv 0.04 -0.03 0\nv 0.04 0.03 0\nv -0.04 0.03 0\n"
                          "v -0.04 -0.03 0.2\nv 0.04 -0.03 0.2\nv 0.04 0.03 0.2\nv -0.04 0.03 0.2\n"
                          "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                          "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n");
  const gears::test::CliRun box = reach_task(file("box.obj"), file("box.json"));
  EXPECT_NE(box.out.find("grasped 8.0 cm up where its radius is 3.0 cm"), std::string::npos)
      << box.out;
  const gears::test::CliRun missing =
      try_run(reach_task_command(file("nothere.obj"), file("x.json")));
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("nothere.obj does not exist"), std::string::npos) << missing.err;
  const gears::test::CliRun npz =
      try_run(reach_task_command(file("box.json"), file("x.json"), "--radius 0.03"));
  EXPECT_NE(npz.code, 0);
  EXPECT_NE(npz.err.find("is not a mesh gears reads"), std::string::npos) << npz.err;
  EXPECT_FALSE(fs::exists(file("x.json")));
}

TEST_F(ExampleTask, TheReachTaskTakesAMeshInMillimetres) {
  // The same scan written in mm: with --unit mm the task places it as the metre file, and tells
  // gears the unit; without, the script stops and names the option.
  const std::string scan = gears::test::ycb_mesh("006_mustard_bottle");
  if (scan.empty()) GTEST_SKIP() << "YCB data not found under " << gears::test::shared_dir();
  gears::test::write_scaled_obj(scan, file("mustard_mm.obj"), 1000.0);
  reach_task(scan, file("m.json"));
  reach_task(file("mustard_mm.obj"), file("mm.json"), "--unit mm");
  ASSERT_FALSE(HasFailure());
  const auto m = nlohmann::json::parse(gears::test::read_text(file("m.json")));
  const auto mm = nlohmann::json::parse(gears::test::read_text(file("mm.json")));
  EXPECT_FALSE(m.contains("obj_mesh_unit"));
  EXPECT_EQ(mm.at("obj_mesh_unit"), "mm");
  for (const char* key : {"obj_transl", "wrist_pos"})
    for (size_t t = 0; t < m.at(key).size(); ++t)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(mm.at(key)[t][c].get<double>(), m.at(key)[t][c].get<double>(), 1e-6)
            << key << " frame " << t;
  const gears::test::CliRun as_m =
      try_run(reach_task_command(file("mustard_mm.obj"), file("x.json")));
  EXPECT_NE(as_m.code, 0);
  EXPECT_NE(as_m.err.find("--unit cm or mm"), std::string::npos) << as_m.err;
}

// The largest difference of 'joints' and of 'joints_init' between two sequence files, and the
// frame counts.
const char* kJointDifference = R"PY(
import sys
import numpy as np
a, b = np.load(sys.argv[1]), np.load(sys.argv[2])
print(len(a['joints']), len(b['joints']), '%.3g' % np.abs(a['joints'] - b['joints']).max(),
      '%.3g' % np.abs(a['joints_init'] - b['joints_init']).max())
)PY";

TEST_F(ExampleTask, TheCppExamplesSynthesizeAsTheCommandLineDoes) {
#ifndef GEARS_EXAMPLES_DIR
  GTEST_SKIP() << "built without the C++ examples (GEARS_BUILD_EXAMPLES)";
#else
  const fs::path bin(GEARS_EXAMPLES_DIR);
  gears("grasp --kind bottle --size 0.2 --count 0 -o '" + file("bottle.npz") + "'");
  reach_task(file("bottle.obj"), file("task.json"));
  gears("synthesize '" + file("task.json") + "' -o '" + file("cli.npz") + "'");
  // synthesize_task: the library's synthesize() with the CLI's defaults gives its result.
  const gears::test::CliRun lib = run("'" + (bin / "synthesize_task").string() + "' '" +
                                      file("task.json") + "' '" + file("lib.npz") + "'");
  EXPECT_NE(lib.out.find("60 frames"), std::string::npos) << lib.out;
  EXPECT_NE(lib.out.find("index_tip"), std::string::npos) << lib.out;  // the tips it prints
  gears::test::write_text(file("diff.py"), kJointDifference);
  auto difference = [&](const std::string& other) {
    const gears::test::CliRun d =
        run("/usr/bin/python3 '" + file("diff.py") + "' '" + file("cli.npz") + "' '" + other + "'");
    std::istringstream in(d.out);
    int frames_a = 0, frames_b = 0;
    double joints = 1.0, init = 1.0;
    EXPECT_TRUE(in >> frames_a >> frames_b >> joints >> init) << d.out;
    EXPECT_EQ(frames_a, 60);
    EXPECT_EQ(frames_b, 60);
    return std::make_pair(joints, init);
  };
  const auto [joints, init] = difference(file("lib.npz"));
  EXPECT_LT(joints, 1e-6);
  EXPECT_LT(init, 1e-6);

  // stream_task, waiting for every future frame: the networks' joints of offline synthesis
  // (the fit runs per chunk of final frames, so 'joints' differ by the fit alone).
  const gears::test::CliRun stream = run("'" + (bin / "stream_task").string() + "' '" +
                                         file("task.json") + "' '" + file("stream.npz") + "' -1");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      stream.out, m, std::regex(R"(at most (\d+) frames after it came in \(the bound: (\d+)\))")))
      << stream.out;
  EXPECT_LE(std::stoi(m[1]), std::stoi(m[2]));
  EXPECT_EQ(std::stoi(m[2]), 59);  // a 30-frame window and the features' 1 s look-ahead
  // Equal to 1e-7 on every frame but one: the poses it pushes went through the task's float32
  // rows, and at frame 10, where the reach begins, that rounding moves the networks' joints by
  // 0.18 mm (`gears stream` fed the same float32-rounded poses as JSON does the same).
  const auto [stream_joints, stream_init] = difference(file("stream.npz"));
  EXPECT_LT(stream_init, 5e-4);
  EXPECT_LT(stream_joints, 0.01);  // per-chunk fitting: within a centimetre everywhere
  gears("export '" + file("stream.npz") + "' -o '" + file("stream.glb") + "'");  // a whole clip
#endif
}

}  // namespace
