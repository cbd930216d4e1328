/// @file
/// @brief Self-attention, the interleaved spatio-temporal layers and the JointDisplacementNet.
#include "gears/nn/joint_displacement_net.hpp"

#include <cmath>

namespace gears {

SelfAttentionImpl::SelfAttentionImpl(const SelfAttentionOptions& options) : m_options(options) {
  TORCH_CHECK(options.d_model() % options.heads() == 0, "SelfAttention: d_model ",
              options.d_model(), " not divisible by heads ", options.heads());
  m_qkv = register_module("qkv", torch::nn::Linear(options.d_model(), 3 * options.d_model()));
  m_proj = register_module("proj", torch::nn::Linear(options.d_model(), options.d_model()));
  m_dropout = register_module("dropout", torch::nn::Dropout(options.dropout()));
}

torch::Tensor SelfAttentionImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 3 && x.size(2) == m_options.d_model(), "SelfAttention expects [S,L,",
              m_options.d_model(), "], got ", x.sizes());
  const std::int64_t S = x.size(0), L = x.size(1), d = m_options.d_model(), H = m_options.heads(),
                     dh = d / H;
  // [S,L,3d] → [3,S,H,L,dh]
  const torch::Tensor qkv = m_qkv(x).view({S, L, 3, H, dh}).permute({2, 0, 3, 1, 4});
  const torch::Tensor q = qkv[0] * (1.0 / std::sqrt(static_cast<double>(dh)));
  const torch::Tensor k = qkv[1], v = qkv[2];
  torch::Tensor att = torch::softmax(torch::matmul(q, k.transpose(-2, -1)), -1);  // [S,H,L,L]
  att = m_dropout(att);
  const torch::Tensor o = torch::matmul(att, v).permute({0, 2, 1, 3}).reshape({S, L, d});
  return m_proj(o);
}

SpatioTemporalLayerImpl::SpatioTemporalLayerImpl(const SpatioTemporalLayerOptions& options)
    : m_options(options) {
  const int d = options.d_model();
  if (options.mixer() == "attention") {
    m_attention = register_module(
        "attention",
        SelfAttention(SelfAttentionOptions(d, options.heads()).dropout(options.dropout())));
  } else {
    TORCH_CHECK(options.mixer() == "fc", "SpatioTemporalLayer: unknown mixer ", options.mixer());
    m_mix = register_module("mix", torch::nn::Linear(2 * d, d));
  }
  m_norm1 = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
  m_norm2 = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
  m_ffn1 = register_module("ffn1", torch::nn::Linear(d, options.ffn()));
  m_ffn2 = register_module("ffn2", torch::nn::Linear(options.ffn(), d));
  m_dropout = register_module("dropout", torch::nn::Dropout(options.dropout()));
}

torch::Tensor SpatioTemporalLayerImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(3) == m_options.d_model(),
              "SpatioTemporalLayer expects [B,T,J,", m_options.d_model(), "], got ", x.sizes());
  const std::int64_t B = x.size(0), T = x.size(1), J = x.size(2), d = x.size(3);
  const bool temporal = m_options.axis() == MixAxis::kTemporal;
  torch::Tensor mixed;
  if (m_attention) {
    if (temporal) {
      // Sequences = one joint over all frames (Eq. 10).
      const torch::Tensor xs = x.permute({0, 2, 1, 3}).reshape({B * J, T, d});
      mixed = m_attention(xs).view({B, J, T, d}).permute({0, 2, 1, 3});
    } else {
      // Sequences = all joints of one frame (Eq. 8).
      mixed = m_attention(x.reshape({B * T, J, d})).view({B, T, J, d});
    }
  } else {
    const torch::Tensor mean = x.mean(temporal ? 1 : 2, /*keepdim=*/true).expand_as(x);
    mixed = m_mix(torch::cat({x, mean}, -1));
  }
  torch::Tensor h = m_norm1(x + m_dropout(mixed));
  const torch::Tensor f = m_ffn2(m_dropout(torch::relu(m_ffn1(h))));
  return m_norm2(h + m_dropout(f));
}

torch::Tensor position_code_2d(std::int64_t T, std::int64_t J, std::int64_t d,
                               const torch::TensorOptions& options) {
  TORCH_CHECK(d % 4 == 0, "position_code_2d: d must be divisible by 4, got ", d);
  const std::int64_t half = d / 2;
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  // Frequencies 1 / 10000^(2i/half), i = 0 … half/2 − 1.
  const torch::Tensor freq =
      torch::exp(torch::arange(0, half, 2, f64) * (-std::log(10000.0) / static_cast<double>(half)));
  auto code = [&](std::int64_t n) {  // [n, half], interleaved sin/cos
    const torch::Tensor a = torch::arange(n, f64).unsqueeze(1) * freq.unsqueeze(0);
    return torch::stack({torch::sin(a), torch::cos(a)}, -1).reshape({n, half});
  };
  const torch::Tensor ct = code(T).unsqueeze(1).expand({T, J, half});
  const torch::Tensor cj = code(J).unsqueeze(0).expand({T, J, half});
  return torch::cat({ct, cj}, -1).to(options.device(), options.dtype().toScalarType());
}

JointDisplacementNetImpl::JointDisplacementNetImpl(const JointDisplacementNetOptions& options)
    : m_options(options) {
  m_layers = register_module("layers", torch::nn::ModuleList());
  for (int b = 0; b < options.blocks(); ++b)
    for (MixAxis axis : {MixAxis::kTemporal, MixAxis::kSpatial})
      m_layers->push_back(SpatioTemporalLayer(
          SpatioTemporalLayerOptions(options.d_model(), options.heads(), options.ffn(), axis)
              .dropout(options.dropout())
              .mixer(options.mixer())));
  m_head = register_module("head", torch::nn::Linear(options.d_model(), 3));
  // Start the refinement near the identity (outputs are in centimetres, GearsModel scales
  // them to metres): the default init's offsets would dominate the first epochs.
  torch::NoGradGuard no_grad;
  m_head->weight.mul_(0.1);
  m_head->bias.zero_();
}

torch::Tensor JointDisplacementNetImpl::local_displacements(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(3) == m_options.d_model(),
              "JointDisplacementNet expects X [B,T,J,", m_options.d_model(), "], got ", x.sizes());
  torch::Tensor h = x + position_code_2d(x.size(1), x.size(2), x.size(3), x.options()).unsqueeze(0);
  for (const auto& layer : *m_layers) h = layer->as<SpatioTemporalLayer>()->forward(h);
  return m_head(h);
}

torch::Tensor JointDisplacementNetImpl::forward(const torch::Tensor& x,
                                                const torch::Tensor& rotations) {
  TORCH_CHECK(rotations.dim() == 5 && rotations.size(3) == 3 && rotations.size(4) == 3 &&
                  rotations.sizes().slice(0, 3) == x.sizes().slice(0, 3),
              "JointDisplacementNet: rotations must be [B,T,J,3,3] matching X ", x.sizes(),
              ", got ", rotations.sizes());
  const torch::Tensor dbar = local_displacements(x);                // [B,T,J,3]
  return torch::matmul(rotations, dbar.unsqueeze(-1)).squeeze(-1);  // Eq. 11
}

}  // namespace gears
