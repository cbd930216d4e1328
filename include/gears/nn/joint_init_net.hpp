/// @file
/// @brief JointInitNet (paper §3.1, Eq. 1–2): cube-sensor PointNet ⊕ trajectory features → MLP →
/// the 20 non-wrist joints relative to the wrist.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "gears/nn/object_encoder.hpp"

namespace gears {

/// Options of the JointInitNet (DESIGN §5: head 316 → 128 → 256 → 128 → 60).
struct JointInitNetOptions {
  TORCH_ARG(ObjectEncoderOptions, encoder) = ObjectEncoderOptions();
  TORCH_ARG(int, trajectory_dim) = 252;  ///< 21 samples × 12 values
  TORCH_ARG(std::vector<int>, head_hidden) = std::vector<int>{128, 256, 128};
  TORCH_ARG(double, dropout) = 0.1;
  TORCH_ARG(int, num_joints) = 20;  ///< predicted joints (all but the wrist)
};

/// PointNet(cube points) ⊕ trajectory → (Linear → LayerNorm → ReLU → Dropout)* → Linear.
class JointInitNetImpl : public torch::nn::Module {
 public:
  explicit JointInitNetImpl(const JointInitNetOptions& options);
  /// cube_points: [B, N, 6]; trajectory: [B, trajectory_dim] → joints [B, 20, 3] relative to
  /// the wrist, in the wrist frame (j_init of Eq. 2). B is any batch (frames of many windows).
  torch::Tensor forward(const torch::Tensor& cube_points, const torch::Tensor& trajectory);
  /// The head's input, PointNet(cube points) ⊕ trajectory: [B, context_dim()].
  torch::Tensor context(const torch::Tensor& cube_points, const torch::Tensor& trajectory);
  int context_dim() const { return m_options.encoder().out() + m_options.trajectory_dim(); }

 private:
  JointInitNetOptions m_options;
  ObjectEncoder m_encoder{nullptr};
  torch::nn::Sequential m_head{nullptr};
};
TORCH_MODULE(JointInitNet);

}  // namespace gears
