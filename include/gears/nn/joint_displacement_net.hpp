/// @file
/// @brief JointDisplacementNet (paper §3.3, Eq. 8–11): interleaved temporal and spatial
/// self-attention over [B,T,J,C], a linear head giving displacements in the template frames,
/// rotated back by each joint's global rotation.
#pragma once

#include <torch/torch.h>

#include <string>

namespace gears {

/// Options of one multi-head self-attention.
struct SelfAttentionOptions {
  SelfAttentionOptions(int d_model, int heads) : d_model_(d_model), heads_(heads) {}
  TORCH_ARG(int, d_model);
  TORCH_ARG(int, heads);
  TORCH_ARG(double, dropout) = 0.1;
};

/// softmax(Q Kᵀ / √l) V per head (Eq. 9), written as batched matrix products; Q, K, V come from
/// one fused Linear.
class SelfAttentionImpl : public torch::nn::Module {
 public:
  explicit SelfAttentionImpl(const SelfAttentionOptions& options);
  /// x: [S, L, d] (S independent sequences of length L) → [S, L, d].
  torch::Tensor forward(const torch::Tensor& x);

 private:
  SelfAttentionOptions m_options;
  torch::nn::Linear m_qkv{nullptr};
  torch::nn::Linear m_proj{nullptr};
  torch::nn::Dropout m_dropout{nullptr};
};
TORCH_MODULE(SelfAttention);

/// Which axis of [B,T,J,C] a layer mixes along.
enum class MixAxis { kTemporal, kSpatial };

/// Options of one interleaved layer.
struct SpatioTemporalLayerOptions {
  SpatioTemporalLayerOptions(int d_model, int heads, int ffn, MixAxis axis)
      : d_model_(d_model), heads_(heads), ffn_(ffn), axis_(axis) {}
  TORCH_ARG(int, d_model);
  TORCH_ARG(int, heads);
  TORCH_ARG(int, ffn);
  TORCH_ARG(MixAxis, axis);
  TORCH_ARG(double, dropout) = 0.1;
  /// "attention" (Eq. 8–10) or "fc": the Table 3 ablation, where the mixer is a Linear over
  /// concat(x, mean of x along the axis) instead of self-attention; the FFN stays per joint.
  TORCH_ARG(std::string, mixer) = "attention";
};

/// Post-norm transformer layer along one axis: x = LN(x + mix(x)); x = LN(x + FFN(x)).
class SpatioTemporalLayerImpl : public torch::nn::Module {
 public:
  explicit SpatioTemporalLayerImpl(const SpatioTemporalLayerOptions& options);
  /// x: [B, T, J, d] → [B, T, J, d]. Temporal: sequences are joints over frames (Eq. 10);
  /// spatial: sequences are the joints of one frame (Eq. 8).
  torch::Tensor forward(const torch::Tensor& x);

 private:
  SpatioTemporalLayerOptions m_options;
  SelfAttention m_attention{nullptr};
  torch::nn::Linear m_mix{nullptr};
  torch::nn::LayerNorm m_norm1{nullptr}, m_norm2{nullptr};
  torch::nn::Linear m_ffn1{nullptr}, m_ffn2{nullptr};
  torch::nn::Dropout m_dropout{nullptr};
};
TORCH_MODULE(SpatioTemporalLayer);

/// Options of the JointDisplacementNet (DESIGN §5: d = 256, 4 heads, FFN 512, 2 blocks).
struct JointDisplacementNetOptions {
  TORCH_ARG(int, d_model) = 256;
  TORCH_ARG(int, heads) = 4;
  TORCH_ARG(int, ffn) = 512;
  TORCH_ARG(int, blocks) = 2;
  TORCH_ARG(double, dropout) = 0.1;
  TORCH_ARG(std::string, mixer) = "attention";
};

/// The 2-D sinusoidal position code over (frame, joint): channels [0, d/2) encode the frame
/// index, [d/2, d) the joint index, each as interleaved sin/cos at geometric frequencies.
/// Returns [T, J, d] on `options`' device and dtype.
torch::Tensor position_code_2d(std::int64_t T, std::int64_t J, std::int64_t d,
                               const torch::TensorOptions& options = {});

/// blocks × (temporal layer, spatial layer), then Linear d → 3 (d̄ in the template frame).
class JointDisplacementNetImpl : public torch::nn::Module {
 public:
  explicit JointDisplacementNetImpl(const JointDisplacementNetOptions& options);
  /// x: [B, T, J, d] = concat(f, e) (Eq. 7); rotations: [B, T, J, 3, 3], each joint's global
  /// rotation ∏ R_{i,pa(i)} → displacements d [B, T, J, 3] in the rotations' frame (Eq. 11).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& rotations);
  /// The displacements d̄ in the template frames, before Eq. 11: [B, T, J, d] → [B, T, J, 3].
  torch::Tensor local_displacements(const torch::Tensor& x);

 private:
  JointDisplacementNetOptions m_options;
  torch::nn::ModuleList m_layers{nullptr};
  torch::nn::Linear m_head{nullptr};
};
TORCH_MODULE(JointDisplacementNet);

}  // namespace gears
