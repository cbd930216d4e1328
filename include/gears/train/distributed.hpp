/// @file
/// @brief Distributed data parallel on LibTorch's c10d with Gloo: each rank trains on its own
/// part of every batch and the gradients are averaged, so N ranks take the same steps as one
/// process with the combined batch.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace gears {

struct DistributedOptions {
  int rank = 0;
  int world_size = 1;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  /// Reads RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT where set, over the defaults.
  static DistributedOptions from_env();
  bool enabled() const { return world_size > 1; }
};

/// The process group (absent for world_size 1: every call is then a no-op).
class Distributed {
 public:
  explicit Distributed(const DistributedOptions& options);
  ~Distributed();
  Distributed(const Distributed&) = delete;
  Distributed& operator=(const Distributed&) = delete;

  int rank() const { return m_options.rank; }
  int world_size() const { return m_options.world_size; }
  bool is_main() const { return m_options.rank == 0; }

  /// Averages the gradients of `parameters` over all ranks (one flattened all-reduce).
  void average_gradients(const std::vector<torch::Tensor>& parameters);
  /// Sum of a value over all ranks.
  double sum(double value);
  /// Copies rank 0's parameters to every rank (at the start, so all ranks agree).
  void broadcast_parameters(const std::vector<torch::Tensor>& parameters);
  void barrier();

 private:
  struct Impl;
  DistributedOptions m_options;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace gears
