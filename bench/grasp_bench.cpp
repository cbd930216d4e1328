/// @brief Static grasp synthesis throughput (issue 4 target: ≥ 100 accepted grasps per minute
/// on 2 cores): grasps/min and acceptance rate on procedural objects of 6–12 cm.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench_main.hpp"
#include "gears/data/grasp_synthesis.hpp"
#include "gears/data/object_mesh.hpp"
#include "gears/hand/open_hand.hpp"

namespace {

const gears::HandModel& hand() {
  static const gears::HandModel h = [] {
    const std::string p = std::string(GEARS_SOURCE_DIR) + "/assets/hands/open_right.npz";
    return std::filesystem::exists(p) ? gears::HandModel::load(p) : gears::make_open_hand();
  }();
  return h;
}

void BM_SynthesizeGrasps(benchmark::State& state, gears::ObjectKind kind, double size,
                         float sdf_pitch = 0.0f) {
  torch::set_num_threads(2);
  const gears::ProceduralObject obj = gears::make_procedural_object(kind, size, 3);
  gears::GraspSynthesisOptions o;
  o.count = 1000;  // run a fixed number of batches, keep everything that passes
  o.max_batches = 2;
  o.sdf_pitch = sdf_pitch;  // 0: the default, 2.5 mm (kAutoSdfPitch)
  int accepted = 0, tried = 0, kept = 0, rej_pd = 0, rej_c = 0, rej_iv = 0, rej_sup = 0;
  double t_opt = 0, t_check = 0;
  double pd = 0, iv = 0, fingers = 0, stab = 0;
  uint64_t seed = 1;
  for (auto _ : state) {
    gears::GraspSynthesisStats st;
    const auto grasps = gears::synthesize_grasps(hand(), obj.mesh, obj.name, o, seed++, {}, &st);
    accepted += st.accepted;
    tried += st.tried;
    rej_pd += st.rejected_penetration;
    rej_c += st.rejected_contacts;
    rej_iv += st.rejected_volume;
    rej_sup += st.rejected_support;
    t_opt += st.optimise_seconds;
    t_check += st.check_seconds;
    kept += static_cast<int>(grasps.size());
    for (const auto& g : grasps) {
      pd += g.penetration_depth;
      iv += g.intersection_volume;
      fingers += g.num_contact_fingers();
      stab += g.stability;
    }
  }
  const double n = std::max(1, kept);
  state.counters["grasps_per_min"] = benchmark::Counter(60.0 * kept, benchmark::Counter::kIsRate);
  state.counters["acceptance"] = tried ? static_cast<double>(accepted) / tried : 0.0;
  state.counters["kept_per_batch"] = static_cast<double>(kept) / (2.0 * state.iterations());
  state.counters["rej_pd"] = rej_pd;
  state.counters["rej_contact"] = rej_c;
  state.counters["rej_iv"] = rej_iv;
  state.counters["rej_support"] = rej_sup;
  state.counters["opt_s"] = t_opt;
  state.counters["check_s"] = t_check;
  state.counters["mean_pd_mm"] = 1e3 * pd / n;
  state.counters["mean_iv_cm3"] = 1e6 * iv / n;
  state.counters["mean_fingers"] = fingers / n;
  state.counters["mean_stability"] = stab / n;
}

BENCHMARK_CAPTURE(BM_SynthesizeGrasps, mug_10cm, gears::ObjectKind::kMug, 0.10)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
// The mug's walls are about one default SDF voxel thick: the same mug on a 1.5 mm grid.
BENCHMARK_CAPTURE(BM_SynthesizeGrasps, mug_10cm_sdf_1p5mm, gears::ObjectKind::kMug, 0.10, 0.0015f)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SynthesizeGrasps, bottle_12cm, gears::ObjectKind::kBottle, 0.12)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SynthesizeGrasps, box_8cm, gears::ObjectKind::kBox, 0.08)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_SynthesizeGrasps, sphere_6cm, gears::ObjectKind::kSphere, 0.06)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  return gears::bench::run_benchmarks(argc, argv);
}
