/// @file
/// @brief GEARS networks: inference time per 30-frame window (paper and cpu-small sizes) and
/// training windows/s (forward + backward + Adam) for cpu-small. Sensors are not included:
/// their inputs are made up front. Repeated runs report mean, median and min.
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>

#include "bench_main.hpp"
#include "gears/nn/config.hpp"
#include "gears/nn/gears_model.hpp"

using namespace gears;

namespace {

ModelConfig config_named(int which) {
  return load_model_config(std::string(GEARS_SOURCE_DIR) + "/configs/" +
                           (which == 0 ? "paper.json" : "cpu-small.json"));
}

struct Window {
  torch::Tensor cube, traj, gt;
  LocalSensing sensing;
};

/// B windows of T frames; `valid` = share of the K local slots holding a point.
Window make_window(const ModelConfig& c, std::int64_t B, std::int64_t T, double valid) {
  Window w;
  w.cube = torch::randn({B, T, c.cube.num_points, 6}) * 0.1;
  w.traj = torch::randn({B, T, c.trajectory.feature_dim()});
  const std::int64_t K = c.local.max_points;
  torch::Tensor mask = (torch::rand({B, T, 21, K, 1}) < valid).to(torch::kFloat);
  w.sensing.points = torch::cat({torch::randn({B, T, 21, K, 6}) * 0.02, mask}, -1);
  w.sensing.rotations = std::get<0>(torch::linalg_qr(torch::randn({B, T, 21, 3, 3})));
  w.sensing.origins = torch::zeros({B, T, 21, 3});
  w.gt = torch::randn({B, T, 21, 3}) * 0.05;
  return w;
}

/// Arguments: config (0 paper, 1 cpu-small), percent of valid local points.
void BM_InferWindow(benchmark::State& state) {
  const ModelConfig c = config_named(static_cast<int>(state.range(0)));
  GearsModel model(c);
  model->eval();
  const Window w = make_window(c, 1, 30, static_cast<double>(state.range(1)) / 100.0);
  torch::InferenceMode guard;
  for (auto _ : state) {
    const torch::Tensor init = model->init_forward(w.cube, w.traj);
    const torch::Tensor refined = model->refine_forward(w.sensing, init);
    benchmark::DoNotOptimize(refined.data_ptr<float>());
  }
}

/// The two halves separately (config, percent valid, half: 0 init, 1 refine).
void BM_InferHalf(benchmark::State& state) {
  const ModelConfig c = config_named(static_cast<int>(state.range(0)));
  GearsModel model(c);
  model->eval();
  const Window w = make_window(c, 1, 30, static_cast<double>(state.range(1)) / 100.0);
  torch::InferenceMode guard;
  const torch::Tensor init = model->init_forward(w.cube, w.traj);
  for (auto _ : state) {
    const torch::Tensor out = state.range(2) == 0 ? model->init_forward(w.cube, w.traj)
                                                  : model->refine_forward(w.sensing, init);
    benchmark::DoNotOptimize(out.data_ptr<float>());
  }
}

/// One training step (forward, loss, backward, Adam) on a batch of cpu-small windows.
/// Argument: percent of valid local points.
void BM_TrainStep(benchmark::State& state) {
  const ModelConfig c = config_named(1);
  GearsModel model(c);
  model->train();
  const std::int64_t B = c.train.batch;
  const Window w = make_window(c, B, c.train.window, static_cast<double>(state.range(0)) / 100.0);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(c.train.lr));
  for (auto _ : state) {
    opt.zero_grad();
    GearsOutput out;
    out.init = model->init_forward(w.cube, w.traj);
    out.refined = model->refine_forward(w.sensing, out.init);
    const GearsLoss l = model->loss(out, w.gt);
    l.total.backward();
    opt.step();
    benchmark::DoNotOptimize(l.total.item<float>());
  }
  state.counters["windows_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * B), benchmark::Counter::kIsRate);
}

double min_of(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

}  // namespace

BENCHMARK(BM_InferWindow)
    ->ArgsProduct({{0, 1}, {100, 40}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->Repetitions(5)
    ->ComputeStatistics("min", min_of)
    ->UseRealTime();
BENCHMARK(BM_InferHalf)
    ->ArgsProduct({{0}, {100}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->Repetitions(3)
    ->ComputeStatistics("min", min_of)
    ->UseRealTime();
BENCHMARK(BM_TrainStep)
    ->Arg(100)
    ->Arg(40)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->Repetitions(3)
    ->ComputeStatistics("min", min_of)
    ->UseRealTime();

int main(int argc, char** argv) {
  return gears::bench::run_benchmarks(argc, argv);
}
