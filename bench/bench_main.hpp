/// @file
/// @brief The main() of gears' Google Benchmark executables: quiet thread pools first
/// (core/thread_env.hpp), then a fixed number of LibTorch threads (this machine's 2 cores).
#pragma once

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "gears/core/thread_env.hpp"

namespace gears::bench {

inline int run_benchmarks(int argc, char** argv, int torch_threads = 2) {
  restart_with_quiet_thread_pools(argv);
  torch::set_num_threads(torch_threads);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace gears::bench
