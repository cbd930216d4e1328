/// @file
/// @brief LocalPointNet f_feat (paper §3.2): one PointNet shared by all joints over the
/// joint-local sensor points in the joint's template frame (Eq. 5–6).
#pragma once

#include <torch/torch.h>

#include <vector>

#include "gears/nn/point_mlp.hpp"

namespace gears {

/// Options (DESIGN §5: 7 → 64 → 128 → 128 over (xyz, normal, mask), masked mean, → 128).
struct LocalPointNetOptions {
  TORCH_ARG(std::vector<int>, hidden) = std::vector<int>{64, 128, 128};
  TORCH_ARG(int, out) = 128;
  /// kMaskedMean (the authors' code) or kMaskedMax (PointNet's max-pool over the valid points).
  TORCH_ARG(PointPool, pool) = PointPool::kMaskedMean;
};

/// Point-wise layers, a masked pool over each joint's points, Linear.
class LocalPointNetImpl : public torch::nn::Module {
 public:
  /// Channels of a local point: xyz (3), normal (3), mask (1: valid, 0: padding).
  static constexpr int kInChannels = 7;
  static constexpr int kMaskChannel = 6;

  explicit LocalPointNetImpl(const LocalPointNetOptions& options);
  /// points: [B, T, J, K, 7] → features f [B, T, J, out]. A padding point (mask 0) never changes
  /// the output; a joint without valid points pools to zeros. In inference (eval, no grad) the
  /// chunked path runs and skips padding points entirely.
  torch::Tensor forward(const torch::Tensor& points);

 private:
  LocalPointNetOptions m_options;
  PointMlp m_mlp{nullptr};
  torch::nn::Linear m_out{nullptr};
};
TORCH_MODULE(LocalPointNet);

/// Options of g_embed (DESIGN §5: 3 → 64 → 128).
struct JointEmbeddingOptions {
  TORCH_ARG(std::vector<int>, hidden) = std::vector<int>{64};
  TORCH_ARG(int, out) = 128;
};

/// g_embed of Eq. 7: (Linear → ReLU)* → Linear on the joint in its template frame.
class JointEmbeddingImpl : public torch::nn::Module {
 public:
  explicit JointEmbeddingImpl(const JointEmbeddingOptions& options);
  /// local_joints: [..., 3] (T_k⁻¹ j_k) → embeddings e [..., out].
  torch::Tensor forward(const torch::Tensor& local_joints);

 private:
  JointEmbeddingOptions m_options;
  torch::nn::Sequential m_mlp{nullptr};
};
TORCH_MODULE(JointEmbedding);

}  // namespace gears
