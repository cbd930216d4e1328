/// @file
/// @brief PointMlp: point-wise Linear → LayerNorm → ReLU layers and their pooled forms.
#include "gears/nn/point_mlp.hpp"

#include <ATen/Parallel.h>

#include <limits>

#include "kernels.hpp"

namespace gears {

PointMlpImpl::PointMlpImpl(const PointMlpOptions& options) : m_options(options) {
  TORCH_CHECK(!options.widths().empty(), "PointMlp needs at least one layer");
  m_linears = register_module("linears", torch::nn::ModuleList());
  m_norms = register_module("norms", torch::nn::ModuleList());
  int c = options.in_channels();
  for (int w : options.widths()) {
    m_linears->push_back(torch::nn::Linear(c, w));
    m_norms->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({w})));
    c = w;
  }
}

torch::Tensor PointMlpImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.size(-1) == m_options.in_channels(), "PointMlp: expected ", m_options.in_channels(),
              " input channels, got shape ", x.sizes());
  torch::Tensor h = x;
  for (std::size_t i = 0; i < m_linears->size(); ++i) {
    h = m_linears[i]->as<torch::nn::Linear>()->forward(h);
    h = torch::relu(m_norms[i]->as<torch::nn::LayerNorm>()->forward(h));
  }
  return h;
}

torch::Tensor PointMlpImpl::forward_pooled(const torch::Tensor& x, PointPool pool,
                                           int mask_channel) {
  TORCH_CHECK(x.dim() == 3, "PointMlp::forward_pooled expects [G,K,C], got ", x.sizes());
  const torch::Tensor h = forward(x);  // [G,K,C]
  if (pool == PointPool::kMax) return std::get<0>(h.max(1));
  TORCH_CHECK(mask_channel >= 0 && mask_channel < x.size(2), "PointMlp: bad mask channel");
  // Masked mean as a batched product [G,1,K]·[G,K,C]; no masked copy of h.
  const torch::Tensor m = (x.select(2, mask_channel) > 0.5).to(h.scalar_type());  // [G,K]
  const torch::Tensor sum = torch::bmm(m.unsqueeze(1), h).squeeze(1);             // [G,C]
  return sum / m.sum(1, /*keepdim=*/true).clamp_min(1.0);
}

torch::Tensor PointMlpImpl::pooled_inference(const torch::Tensor& x_in, PointPool pool,
                                             int mask_channel) {
  TORCH_CHECK(x_in.dim() == 3, "PointMlp::pooled_inference expects [G,K,C], got ", x_in.sizes());
  TORCH_CHECK(x_in.size(2) == m_options.in_channels(), "PointMlp: expected ",
              m_options.in_channels(), " input channels, got shape ", x_in.sizes());
  torch::NoGradGuard no_grad;
  if (!x_in.device().is_cpu() || x_in.scalar_type() != torch::kFloat || is_training())
    return forward_pooled(x_in, pool, mask_channel);
  const bool is_max = pool == PointPool::kMax;
  TORCH_CHECK(is_max || (mask_channel >= 0 && mask_channel < x_in.size(2)),
              "PointMlp: bad mask channel");

  const torch::Tensor x = x_in.contiguous();
  const std::int64_t G = x.size(0), K = x.size(1);
  const int cin = m_options.in_channels();
  const std::size_t L = m_linears->size();
  const int cout = out_channels();
  torch::Tensor out = is_max ? torch::full({G, cout}, -std::numeric_limits<float>::infinity())
                             : torch::zeros({G, cout});
  if (G == 0 || K == 0) return is_max ? out.zero_() : out;

  // Layer parameters; the first (narrow) Linear is fused with its norm, its weight transposed.
  std::vector<torch::Tensor> weights, biases, gammas, betas;
  std::vector<float> eps;
  for (std::size_t i = 0; i < L; ++i) {
    auto lin = m_linears[i]->as<torch::nn::Linear>();
    auto norm = m_norms[i]->as<torch::nn::LayerNorm>();
    weights.push_back(i == 0 ? lin->weight.t().contiguous() : lin->weight);
    biases.push_back(lin->bias.contiguous());
    gammas.push_back(norm->weight.contiguous());
    betas.push_back(norm->bias.contiguous());
    eps.push_back(static_cast<float>(norm->options.eps()));
  }

  const std::int64_t R = std::max<std::int64_t>(kPointChunkRows, K);
  // Buffers reused by every chunk: fresh large allocations cost page faults (DESIGN §7).
  std::vector<torch::Tensor> h;
  for (int w : m_options.widths()) h.push_back(torch::empty({R, w}));
  torch::Tensor packed = is_max ? torch::Tensor() : torch::empty({R, cin});
  const float* xp = x.data_ptr<float>();
  float* outp = out.data_ptr<float>();

  struct Segment {
    std::int64_t group, begin, count;
  };
  std::vector<Segment> segments;
  std::int64_t g = 0;
  while (g < G) {
    segments.clear();
    const float* chunk_in = nullptr;
    std::int64_t rows = 0;
    if (is_max) {
      // Every point counts: whole groups straight from the input, no copy.
      const std::int64_t n = std::min<std::int64_t>(G - g, std::max<std::int64_t>(1, R / K));
      for (std::int64_t i = 0; i < n; ++i) segments.push_back({g + i, i * K, K});
      chunk_in = xp + g * K * cin;
      rows = n * K;
      g += n;
    } else {
      // Pack the valid points of as many groups as fit; padded points never enter a layer.
      float* pk = packed.data_ptr<float>();
      while (g < G) {
        const float* gx = xp + g * K * cin;
        std::int64_t count = 0;
        for (std::int64_t k = 0; k < K; ++k) count += gx[k * cin + mask_channel] > 0.5f;
        if (rows + count > R) break;
        if (count > 0) {
          for (std::int64_t k = 0; k < K; ++k)
            if (gx[k * cin + mask_channel] > 0.5f) {
              std::copy(gx + k * cin, gx + (k + 1) * cin, pk + rows * cin);
              ++rows;
            }
          segments.push_back({g, rows - count, count});
        }
        ++g;
      }
      chunk_in = pk;
    }
    if (rows == 0) continue;

    // Layer 0: narrow input, fused Linear + LayerNorm + ReLU.
    {
      const int w = static_cast<int>(h[0].size(1));
      float* o = h[0].data_ptr<float>();
      const float *wt = weights[0].data_ptr<float>(), *b = biases[0].data_ptr<float>(),
                  *ga = gammas[0].data_ptr<float>(), *be = betas[0].data_ptr<float>();
      at::parallel_for(0, rows, 128, [&](std::int64_t b0, std::int64_t b1) {
        kernels::small_linear_ln_relu(chunk_in, cin, b0, b1, cin, wt, b, ga, be, w, eps[0], o);
      });
    }
    // Wider layers: a matrix product over the chunk, then bias + LayerNorm + ReLU in place.
    for (std::size_t i = 1; i < L; ++i) {
      torch::Tensor dst = h[i].narrow(0, 0, rows);
      torch::mm_out(dst, h[i - 1].narrow(0, 0, rows), weights[i].t());
      const int w = static_cast<int>(h[i].size(1));
      float* d = dst.data_ptr<float>();
      const float *b = biases[i].data_ptr<float>(), *ga = gammas[i].data_ptr<float>(),
                  *be = betas[i].data_ptr<float>();
      at::parallel_for(0, rows, 128, [&](std::int64_t b0, std::int64_t b1) {
        kernels::bias_ln_relu_inplace(d, b0, b1, w, b, ga, be, eps[i]);
      });
    }
    const float* last = h[L - 1].data_ptr<float>();
    at::parallel_for(
        0, static_cast<std::int64_t>(segments.size()), 1, [&](std::int64_t s0, std::int64_t s1) {
          for (std::int64_t s = s0; s < s1; ++s) {
            const Segment& seg = segments[static_cast<std::size_t>(s)];
            float* o = outp + seg.group * cout;
            kernels::reduce_rows(last + seg.begin * cout, 0, seg.count, cout, is_max, o);
            if (!is_max) {
              const float inv = 1.f / static_cast<float>(seg.count);
              for (int c = 0; c < cout; ++c) o[c] *= inv;
            }
          }
        });
  }
  return out;
}

}  // namespace gears
