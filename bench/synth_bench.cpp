/// @file
/// @brief End-to-end synthesis (issue 6): a 120-frame reach-and-carry of a procedural mug with
/// the shipped model (an untrained cpu-small model of the same size when it is absent),
/// split by stage (sensors, networks, IK + local sensor, fitting); and the streaming
/// synthesizer's time per pushed frame. Target: under 2 s per 120 frames on 2 cores.
#include <benchmark/benchmark.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "bench_main.hpp"
#include "gears/core/paths.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/object_mesh.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/nn/config.hpp"
#include "gears/synth/streaming.hpp"
#include "gears/synth/synthesize.hpp"

using namespace gears;

namespace {

/// 0: the shipped model (an untrained cpu-small model of the same size when it is absent);
/// 1: an untrained model at the paper's sizes (configs/paper.json), for the timing only.
Checkpoint& model(int which = 0) {
  static Checkpoint ck[2];
  if (!ck[which].model) {
    const std::string shipped =
        (std::filesystem::path(assets_dir()) / "models/gears-cpu-small.ckpt").string();
    if (which == 0 && std::filesystem::exists(shipped)) {
      ck[which] = load_checkpoint(shipped);
    } else {
      ck[which].config = load_model_config(std::string(GEARS_SOURCE_DIR) + "/configs/" +
                                           (which == 0 ? "cpu-small.json" : "paper.json"));
      torch::manual_seed(0);
      ck[which].model = GearsModel(ck[which].config);
    }
  }
  return ck[which];
}

const TriangleMesh& mug() {
  static const TriangleMesh m = make_procedural_object(ObjectKind::kMug, 0.10, 1).mesh;
  return m;
}

/// 120 frames at 30 fps: the palm (−y) comes down onto the mug over 2 s, then hand and mug
/// lift together and turn for 2 s.
Sequence reach_and_carry() {
  const int T = 120;
  Sequence s;
  s.fps = 30;
  s.obj_mesh = "mug";
  s.obj_transl.resize(T, 3);
  s.obj_orient.resize(T, 3);
  s.wrist_pos.resize(T, 3);
  s.wrist_orient.resize(T, 3);
  const RigidTransform grasp{axis_angle_to_matrix(Vec3d(M_PI / 2, 0, 0)), Vec3d(0.02, 0, 0.12)};
  for (int t = 0; t < T; ++t) {
    const double reach = std::max(0.0, 1.0 - t / 60.0), carry = std::max(0.0, (t - 60) / 60.0);
    const RigidTransform object{axis_angle_to_matrix(Vec3d(0, 0, 0.8 * carry)),
                                Vec3d(0, 0, 0.15 * carry)};
    RigidTransform wrist = object * grasp;
    wrist.t += Vec3d(0, 0, 0.2 * reach);
    s.obj_transl.row(t) = object.t.cast<float>().transpose();
    s.obj_orient.row(t) = matrix_to_axis_angle(object.R).cast<float>().transpose();
    s.wrist_pos.row(t) = wrist.t.cast<float>().transpose();
    s.wrist_orient.row(t) = matrix_to_axis_angle(wrist.R).cast<float>().transpose();
  }
  return s;
}

/// Argument: 0 the shipped model, 1 paper sizes, 2 the shipped model with fitting's
/// penetration term (`gears synthesize --penetration-weight 1`: its field is built per call).
void BM_Synthesize120Frames(benchmark::State& state) {
  const HandModel hand = load_hand_or_default("", "right");
  const Sequence task = reach_and_carry();
  Checkpoint& ck = model(state.range(0) == 1 ? 1 : 0);
  SynthesisOptions options;
  if (state.range(0) == 2) options.fitting.w_penetration = 1.0f;
  SynthesisTimings sum;
  for (auto _ : state) {
    SynthesisTimings t;
    const Sequence out = synthesize(task, mug(), ck, hand, options, &t);
    benchmark::DoNotOptimize(out.joints.data());
    sum.sensors += t.sensors, sum.networks += t.networks, sum.ik_and_local += t.ik_and_local;
    sum.fitting += t.fitting, sum.total += t.total;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["sensors_ms"] = 1e3 * sum.sensors / n;
  state.counters["networks_ms"] = 1e3 * sum.networks / n;
  state.counters["ik_local_ms"] = 1e3 * sum.ik_and_local / n;
  state.counters["fitting_ms"] = 1e3 * sum.fitting / n;
  state.counters["total_ms"] = 1e3 * sum.total / n;
  // The scene: object surface samples, the mesh query and the penetration field.
  state.counters["scene_ms"] =
      1e3 * (sum.total - sum.sensors - sum.networks - sum.ik_and_local - sum.fitting) / n;
  // Windows of the default 30 frames with 15 overlap over 120 frames: 7.
  state.counters["networks_ms_per_window"] = 1e3 * sum.networks / n / 7;
}

/// Streaming: mean time per pushed frame (finish included) and the look-ahead in frames.
void BM_StreamingPerFrame(benchmark::State& state) {
  const HandModel hand = load_hand_or_default("", "right");
  const Sequence task = reach_and_carry();
  int latency = 0;
  for (auto _ : state) {
    StreamingSynthesizer s(mug(), model(), hand, "right", task.fps);
    for (int t = 0; t < task.num_frames(); ++t) {
      const RigidTransform w =
          RigidTransform::from_axis_angle(task.wrist_orient.row(t).transpose().cast<double>(),
                                          task.wrist_pos.row(t).transpose().cast<double>());
      const RigidTransform o =
          RigidTransform::from_axis_angle(task.obj_orient.row(t).transpose().cast<double>(),
                                          task.obj_transl.row(t).transpose().cast<double>());
      benchmark::DoNotOptimize(s.push(w, o).joints.data());
    }
    benchmark::DoNotOptimize(s.finish().joints.data());
    latency = s.latency_frames();
  }
  state.counters["ms_per_frame"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * reach_and_carry().num_frames() * 1e-3,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["latency_frames"] = latency;
}

}  // namespace

BENCHMARK(BM_Synthesize120Frames)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();
BENCHMARK(BM_StreamingPerFrame)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

int main(int argc, char** argv) {
  return gears::bench::run_benchmarks(argc, argv);
}
