/// @file
/// @brief The benchmark scene's motion, and `gears bench` end to end: every case timed, the
/// ratios taken against the baseline of the same run, bad cases named.
#include "gears/synth/bench_scene.hpp"

#include <gtest/gtest.h>

#include "gears/core/error.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/io/json.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/sequence_io.hpp"
#include "io/io_test_util.hpp"

using namespace gears;

namespace {

TEST(BenchScene, TheHandComesDownOntoTheMugThenCarriesIt) {
  const int T = 40;
  const Sequence s = mug_reach_and_carry(T);
  ASSERT_EQ(s.num_frames(), T);
  const Trajectory wrist = s.wrist_trajectory(), object = s.object_trajectory();
  // From mid-clip on the hand holds the mug: the wrist's pose in the mug's frame is fixed.
  const RigidTransform held = object.poses[T / 2].inverse() * wrist.poses[T / 2];
  for (int t = T / 2; t < T; ++t) {
    const RigidTransform rel = object.poses[t].inverse() * wrist.poses[t];
    EXPECT_LT((rel.t - held.t).norm(), 1e-6) << "frame " << t;
    EXPECT_LT((rel.R - held.R).norm(), 1e-6) << "frame " << t;
  }
  // Before that the mug stands still and the wrist comes 20 cm straight down.
  EXPECT_LT(object.poses[0].t.norm(), 1e-9);
  EXPECT_NEAR(wrist.poses[0].t.z() - wrist.poses[T / 2].t.z(), 0.2, 1e-6);
  // At the end the mug has risen 15 cm and the wrist is close to its surface.
  EXPECT_NEAR(object.poses[T - 1].t.z(), 0.15 * (T - 1 - T / 2.0) / (T / 2.0), 1e-6);
  const MeshQuery query(bench_mug());
  const Vec3 wrist_on_mug = held.t.cast<float>();
  EXPECT_LT(query.unsigned_distance(wrist_on_mug), 0.1);
  EXPECT_THROW(mug_reach_and_carry(1), Error);
}

class BenchCli : public ::testing::Test {
 protected:
  test::CliRun gears(const std::string& args) const { return test::run_gears_cli(m_dir, args); }
  std::string file(const std::string& name) const { return m_dir.file(name); }
  test::ScratchDir m_dir;
};

TEST_F(BenchCli, ReportsEveryCaseAgainstTheBaselineOfTheSameRun) {
  const std::string json = file("bench.json");
  const test::CliRun r = gears(
      "-q bench --frames 30 --repeat 2 --cases synthesis,streaming,paper-size "
      "--json '" +
      json + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = load_json(json);
  EXPECT_EQ(report["frames"].get<int>(), 30);
  // LibTorch and the hand model alone take tens of MB; the scene is far below a GB.
  EXPECT_GT(report["peak_rss_mb"].get<double>(), 20);
  EXPECT_LT(report["peak_rss_mb"].get<double>(), 4096);
  ASSERT_EQ(report["cases"].size(), 3u);
  const double baseline = report["cases"][0]["total_ms"].get<double>();
  ASSERT_GT(baseline, 0);
  for (const nlohmann::json& c : report["cases"]) {
    const std::string name = c["case"].get<std::string>();
    const double total = c["total_ms"].get<double>();
    EXPECT_EQ(c["runs"].get<int>(), 2) << name;
    EXPECT_GT(total, 0) << name;
    EXPECT_LE(c["min_ms"].get<double>(), total) << name;
    EXPECT_NEAR(c["vs_baseline"].get<double>(), total / baseline, 1e-9) << name;
    EXPECT_NEAR(c["real_time_factor"].get<double>(), 1e3 * 30 / 30.0 / total, 1e-9) << name;
    EXPECT_NE(r.out.find("| " + name + " |"), std::string::npos) << r.out;
    if (name == "streaming") {
      EXPECT_NEAR(c["ms_per_frame"].get<double>() * 30, total, 1e-6);
      EXPECT_GT(c["latency_frames"].get<int>(), 0);
      continue;
    }
    // The stages are parts of the total (medians of each, so allow for their spread).
    double stages = 0;
    for (const char* k : {"sensors_ms", "networks_ms", "ik_and_local_ms", "fitting_ms"}) {
      EXPECT_GE(c[k].get<double>(), 0) << name << " " << k;
      stages += c[k].get<double>();
    }
    EXPECT_GT(c["fitting_ms"].get<double>(), 0) << name;
    EXPECT_LE(stages, 1.5 * total) << name;
  }
  EXPECT_DOUBLE_EQ(report["cases"][0]["vs_baseline"].get<double>(), 1.0);
}

// A task of the user's own (here the benchmark scene written out, left-handed) is timed
// instead of the mug scene: its frame count, its side for streaming.
TEST_F(BenchCli, TimesTheUsersOwnTask) {
  Sequence task = mug_reach_and_carry(24);
  task.side = "left";
  task.obj_mesh = "mug.obj";
  write_mesh(file("mug.obj"), bench_mug().vertices, bench_mug().faces);
  write_sequence(file("task.npz"), task);
  const std::string json = file("task.json");
  const test::CliRun r = gears("-q bench '" + file("task.npz") +
                               "' --repeat 1 --cases synthesis,streaming --json '" + json + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = load_json(json);
  EXPECT_EQ(report["frames"].get<int>(), 24);
  EXPECT_NE(r.out.find("task.npz"), std::string::npos) << r.out;
  EXPECT_GT(report["cases"][1]["latency_frames"].get<int>(), 0);
  // --frames belongs to the mug scene only.
  EXPECT_NE(gears("bench '" + file("task.npz") + "' --frames 30").code, 0);
}

TEST_F(BenchCli, AnUnknownCaseIsNamedWithTheKnownOnes) {
  const test::CliRun r = gears("bench --cases synthesis,warp-speed");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown case 'warp-speed'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("streaming"), std::string::npos) << r.err;
}

}  // namespace
