/// @file
/// @brief End-to-end synthesis (issue 6): a 120-frame reach-and-carry of a procedural mug with
/// the shipped model (an untrained cpu-small model of the same size when it is absent),
/// split by stage (sensors, networks, IK + local sensor, fitting); and the streaming
/// synthesizer's time per pushed frame. Target: under 2 s per 120 frames on 2 cores.
#include <benchmark/benchmark.h>
#include <torch/torch.h>
#include <unistd.h>

#include <filesystem>

#include "bench_main.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/nn/config.hpp"
#include "gears/synth/bench_scene.hpp"
#include "gears/synth/streaming.hpp"
#include "gears/synth/synthesize.hpp"

using namespace gears;

namespace {

/// 0: the shipped model (an untrained cpu-small model of the same size when it is absent);
/// 1: an untrained model at the paper's sizes (configs/paper.json), for the timing only.
Checkpoint& model(int which = 0) {
  static Checkpoint ck[2];
  if (!ck[which].model) {
    const std::string shipped = shipped_model_path();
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

/// Argument: 0 the shipped model, 1 paper sizes, 2 the shipped model with fitting's
/// penetration term (`gears synthesize --penetration-weight 1`: its field is built per call).
void BM_Synthesize120Frames(benchmark::State& state) {
  const HandModel hand = load_hand_or_default("", "right");
  const Sequence task = mug_reach_and_carry();
  Checkpoint& ck = model(state.range(0) == 1 ? 1 : 0);
  SynthesisOptions options;
  if (state.range(0) == 2) options.fitting.w_penetration = 1.0f;
  SynthesisTimings sum;
  for (auto _ : state) {
    SynthesisTimings t;
    const Sequence out = synthesize(task, bench_mug(), ck, hand, options, &t);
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
  const Sequence task = mug_reach_and_carry();
  const Trajectory wrist = task.wrist_trajectory(), object = task.object_trajectory();
  int latency = 0;
  for (auto _ : state) {
    StreamingSynthesizer s(bench_mug(), model(), hand, "right", task.fps);
    for (int t = 0; t < task.num_frames(); ++t)
      benchmark::DoNotOptimize(s.push(wrist.poses[t], object.poses[t]).joints.data());
    benchmark::DoNotOptimize(s.finish().joints.data());
    latency = s.latency_frames();
  }
  state.counters["ms_per_frame"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * mug_reach_and_carry().num_frames() * 1e-3,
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
