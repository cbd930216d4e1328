/// @file
/// @brief ObjectEncoder: the PointNet over the cube-sensor points of paper §3.1.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "gears/nn/point_mlp.hpp"

namespace gears {

/// Options of the ObjectEncoder (DESIGN §5: 6 → 64 → 128, max-pool, Linear 128 → 64).
struct ObjectEncoderOptions {
  TORCH_ARG(int, in_channels) = 6;  ///< xyz + normal in the wrist frame
  TORCH_ARG(std::vector<int>, hidden) = std::vector<int>{64, 128};
  TORCH_ARG(int, out) = 64;
};

/// PointNet: point-wise layers, max-pool over the points, Linear.
class ObjectEncoderImpl : public torch::nn::Module {
 public:
  explicit ObjectEncoderImpl(const ObjectEncoderOptions& options);
  /// points: [B, N, 6] (xyz + normal in the wrist frame, Eq. 1) → global feature [B, out].
  /// In inference (eval mode, no grad) the pooled fast path runs.
  torch::Tensor forward(const torch::Tensor& points);

 private:
  ObjectEncoderOptions m_options;
  PointMlp m_mlp{nullptr};
  torch::nn::Linear m_out{nullptr};
};
TORCH_MODULE(ObjectEncoder);

}  // namespace gears
