/// @file
/// @brief Data-engine throughput: sequences per minute from given grasps (paper §3.5 synthesis,
/// filters and file writing, no grasp synthesis), and with grasp synthesis included.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "gears/core/rotation.hpp"
#include "gears/data/grasp_synthesis.hpp"
#include "gears/data/object_mesh.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/hand/open_hand.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/sequence_io.hpp"

using namespace gears;

namespace {

const HandModel& hand() {
  static const HandModel h = [] {
    const std::string p = std::string(GEARS_SOURCE_DIR) + "/assets/hands/open_right.npz";
    return std::filesystem::exists(p) ? HandModel::load(p) : make_open_hand();
  }();
  return h;
}

/// A hand resting on the object's top, palm down, turned by `yaw`: a stand-in grasp.
StaticGrasp top_grasp(const TriangleMesh& object, double yaw) {
  StaticGrasp g;
  g.betas = Eigen::VectorXf::Zero(hand().num_betas());
  const Mat3d R = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix() *
                  Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitX()).toRotationMatrix();
  g.orient = matrix_to_axis_angle(R).cast<float>();
  g.pose = Eigen::VectorXf::Zero(45);
  for (int k = 0; k < 12; ++k) g.pose[3 * k + 2] = 0.2f;
  const Points v = pose_hand(hand(), grasp_hand_pose(g)).verts;  // transl still zero
  const Eigen::AlignedBox3f b = object.bounding_box();
  const Vec3 c = v.colwise().mean().transpose();
  g.transl = Vec3(b.center().x() - c.x(), b.center().y() - c.y(),
                  b.max().z() + 0.003f - v.col(2).minCoeff());
  return g;
}

/// Sequence synthesis (30 reach + 30 carry frames, the defaults) and writing the right and
/// mirrored-left files, per sequence; grasps given.
void BM_SequencesFromGrasps(benchmark::State& state) {
  const ProceduralObject obj = make_procedural_object(ObjectKind::kMug, 0.1, 3);
  const SequenceSynthesizer synth(hand(), obj.mesh);
  const std::string out =
      (std::filesystem::temp_directory_path() / "gears_data_bench.npz").string();
  uint64_t seed = 0;
  int accepted = 0;
  for (auto _ : state) {
    const SynthesizedSequence r = synth.synthesize(top_grasp(obj.mesh, 0.3 * seed), "m.ply", seed);
    ++seed;
    if (r.accepted()) {
      ++accepted;
      write_sequence(out, r.sequence);
    }
  }
  state.counters["sequences_per_minute"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 60.0, benchmark::Counter::kIsRate);
  state.counters["accepted"] =
      static_cast<double>(accepted) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SequencesFromGrasps)->Unit(benchmark::kMillisecond)->MinTime(5.0)->UseRealTime();

/// Grasp synthesis of 8 grasps of one object, then one sequence per grasp.
void BM_SequencesWithGraspSynthesis(benchmark::State& state) {
  const ProceduralObject obj = make_procedural_object(ObjectKind::kBottle, 0.12, 5);
  const SequenceSynthesizer synth(hand(), obj.mesh);
  GraspSynthesisOptions go;
  go.count = 8;
  uint64_t seed = 0;
  int64_t sequences = 0;
  for (auto _ : state) {
    const std::vector<StaticGrasp> grasps = synthesize_grasps(hand(), obj.mesh, "b", go, seed);
    for (const StaticGrasp& g : grasps) {
      sequences += synth.synthesize(g, "b.ply", seed * 100 + sequences).accepted();
    }
    ++seed;
  }
  state.counters["sequences_per_minute"] =
      benchmark::Counter(static_cast<double>(sequences) * 60.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SequencesWithGraspSynthesis)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
