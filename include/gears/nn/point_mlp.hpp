/// @file
/// @brief PointMlp: the point-wise layers of a PointNet (Linear → LayerNorm → ReLU per layer)
/// with a pooled inference path that never materialises the per-point features of all points.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace gears {

/// Options of a PointMlp: input width and the widths of its layers.
struct PointMlpOptions {
  PointMlpOptions(int in_channels, std::vector<int> widths)
      : in_channels_(in_channels), widths_(std::move(widths)) {}
  TORCH_ARG(int, in_channels);
  TORCH_ARG(std::vector<int>, widths);
};

/// How the per-point features of one group (a frame's cube points, a joint's local points) pool.
enum class PointPool {
  kMax,         ///< max over all K points (ObjectEncoder)
  kMaskedMean,  ///< mean over the points whose mask channel is > 0.5; zeros when none is
  kMaskedMax,   ///< max over the points whose mask channel is > 0.5; zeros when none is (the
                ///< features are ≥ 0 after the last ReLU, so zero is the empty max)
};

/// Whether a pooling mode reads a mask channel (padded points never enter a layer).
inline bool is_masked(PointPool pool) {
  return pool != PointPool::kMax;
}

/// Point-wise layers, each Linear(C_in, C_out) → LayerNorm(C_out) → ReLU, shared by all points.
class PointMlpImpl : public torch::nn::Module {
 public:
  explicit PointMlpImpl(const PointMlpOptions& options);

  /// Per-point features. x: [..., C_in] → [..., C_out]. Differentiable.
  torch::Tensor forward(const torch::Tensor& x);

  /// Pooled features, straightforward form (differentiable): x [G, K, C_in] → [G, C_out].
  /// For the masked modes the validity of a point is x[..., mask_channel] > 0.5.
  torch::Tensor forward_pooled(const torch::Tensor& x, PointPool pool, int mask_channel = -1);

  /// Same result as forward_pooled without autograd, for inference: on the CPU the points run
  /// in cache-sized chunks (padded points are skipped, Linear as a matrix product, LayerNorm
  /// and ReLU fused in place); elsewhere it calls forward_pooled. x: [G, K, C_in] → [G, C_out].
  torch::Tensor pooled_inference(const torch::Tensor& x, PointPool pool, int mask_channel = -1);

  int out_channels() const { return m_options.widths().back(); }
  const PointMlpOptions& options() const { return m_options; }

 private:
  PointMlpOptions m_options;
  torch::nn::ModuleList m_linears;
  torch::nn::ModuleList m_norms;
};
TORCH_MODULE(PointMlp);

/// Rows of points processed together by pooled_inference (about 1 MB of features per layer).
inline constexpr std::int64_t kPointChunkRows = 2048;

}  // namespace gears
