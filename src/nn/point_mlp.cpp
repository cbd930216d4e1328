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
  if (pool == PointPool::kMax) return std::get<0>(forward(x).max(1));
  TORCH_CHECK(mask_channel >= 0 && mask_channel < x.size(2), "PointMlp: bad mask channel");
  // Only the valid points run through the layers (in training most slots are padding: joints
  // away from the object find few points), then a segment sum (or max) onto their groups.
  const std::int64_t G = x.size(0), K = x.size(1), C = x.size(2);
  const torch::Tensor valid = x.select(2, mask_channel) > 0.5;                   // [G,K]
  const torch::Tensor rows = valid.reshape({-1}).nonzero().squeeze(1);           // [P]
  const torch::Tensor h = forward(x.reshape({G * K, C}).index_select(0, rows));  // [P,C_out]
  if (pool == PointPool::kMaskedMax) {
    // Back into the padded layout with zeros in the padding (the features' floor), then max.
    // (index_reduce would avoid the padded copy but warns that it is in beta.)
    const torch::Tensor padded =
        torch::zeros({G * K, h.size(1)}, h.options()).index_copy(0, rows, h);
    return std::get<0>(padded.view({G, K, h.size(1)}).max(1));
  }
  const torch::Tensor group = torch::div(rows, K, "floor");
  const torch::Tensor sum = torch::zeros({G, h.size(1)}, h.options()).index_add(0, group, h);
  return sum / valid.sum(1, /*keepdim=*/true).to(h.scalar_type()).clamp_min(1.0);
}

torch::Tensor PointMlpImpl::pooled_inference(const torch::Tensor& x_in, PointPool pool,
                                             int mask_channel) {
  TORCH_CHECK(x_in.dim() == 3, "PointMlp::pooled_inference expects [G,K,C], got ", x_in.sizes());
  TORCH_CHECK(x_in.size(2) == m_options.in_channels(), "PointMlp: expected ",
              m_options.in_channels(), " input channels, got shape ", x_in.sizes());
  torch::NoGradGuard no_grad;
  if (!x_in.device().is_cpu() || x_in.scalar_type() != torch::kFloat || is_training())
    return forward_pooled(x_in, pool, mask_channel);
  const bool masked = is_masked(pool);
  const bool take_max = pool != PointPool::kMaskedMean;
  TORCH_CHECK(!masked || (mask_channel >= 0 && mask_channel < x_in.size(2)),
              "PointMlp: bad mask channel");

  const torch::Tensor x = x_in.contiguous();
  const std::int64_t G = x.size(0), K = x.size(1);
  const int cin = m_options.in_channels();
  const std::size_t L = m_linears->size();
  const int cout = out_channels();
  // The masked max starts at zero, the features' floor: an empty group pools to zeros.
  torch::Tensor out = masked ? torch::zeros({G, cout})
                             : torch::full({G, cout}, -std::numeric_limits<float>::infinity());
  if (G == 0 || K == 0) return out.zero_();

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
  const float* xp = x.data_ptr<float>();
  float* outp = out.data_ptr<float>();

  // Plan the chunks first (cheap), so that they can then run in parallel, one chunk per task
  // with single-threaded products: no nested thread pools, and a chunk stays in one core's cache.
  struct Segment {
    std::int64_t group, begin, count;
  };
  struct Chunk {
    std::size_t first_segment, num_segments;
    std::int64_t rows;
  };
  std::vector<Segment> segments;
  std::vector<Chunk> chunks;
  std::vector<std::int64_t> counts(static_cast<std::size_t>(masked ? G : 0));
  if (masked)
    at::parallel_for(0, G, 64, [&](std::int64_t g0, std::int64_t g1) {
      for (std::int64_t g = g0; g < g1; ++g) {
        const float* gx = xp + g * K * cin;
        std::int64_t n = 0;
        for (std::int64_t k = 0; k < K; ++k) n += gx[k * cin + mask_channel] > 0.5f;
        counts[static_cast<std::size_t>(g)] = n;
      }
    });
  {
    Chunk cur{0, 0, 0};
    for (std::int64_t g = 0; g < G; ++g) {
      const std::int64_t n = masked ? counts[static_cast<std::size_t>(g)] : K;
      if (n == 0) continue;  // no valid point: the pooled feature stays zero
      if (cur.rows + n > R) {
        chunks.push_back(cur);
        cur = Chunk{segments.size(), 0, 0};
      }
      segments.push_back({g, cur.rows, n});
      ++cur.num_segments;
      cur.rows += n;
    }
    if (cur.rows > 0) chunks.push_back(cur);
  }

  std::vector<const float*> wp, bp, gp, bep;
  for (std::size_t i = 0; i < L; ++i) {
    wp.push_back(weights[i].data_ptr<float>());
    bp.push_back(biases[i].data_ptr<float>());
    gp.push_back(gammas[i].data_ptr<float>());
    bep.push_back(betas[i].data_ptr<float>());
  }
  const std::vector<int>& widths = m_options.widths();

  at::parallel_for(
      0, static_cast<std::int64_t>(chunks.size()), 1, [&](std::int64_t c0, std::int64_t c1) {
        // Buffers reused by every chunk of this task: fresh large allocations cost page faults
        // (DESIGN §7).
        std::vector<std::vector<float>> h(L);
        for (std::size_t i = 0; i < L; ++i) h[i].resize(static_cast<std::size_t>(R * widths[i]));
        std::vector<float> packed(masked ? static_cast<std::size_t>(R * cin) : 0);
        for (std::int64_t ci = c0; ci < c1; ++ci) {
          const Chunk& chunk = chunks[static_cast<std::size_t>(ci)];
          const Segment* seg = segments.data() + chunk.first_segment;
          const std::int64_t rows = chunk.rows;
          const float* in = nullptr;
          if (!masked) {
            // Whole groups are adjacent in the input: read them in place.
            in = xp + seg[0].group * K * cin;
          } else {
            // Pack the valid points; padded points never enter a layer.
            float* pk = packed.data();
            std::int64_t r = 0;
            for (std::size_t s = 0; s < chunk.num_segments; ++s) {
              const float* gx = xp + seg[s].group * K * cin;
              for (std::int64_t k = 0; k < K; ++k)
                if (gx[k * cin + mask_channel] > 0.5f) {
                  std::copy(gx + k * cin, gx + (k + 1) * cin, pk + r * cin);
                  ++r;
                }
            }
            in = pk;
          }
          // Layer 0: narrow input, fused Linear + LayerNorm + ReLU.
          kernels::small_linear_ln_relu(in, cin, 0, rows, cin, wp[0], bp[0], gp[0], bep[0],
                                        widths[0], eps[0], h[0].data());
          // Wider layers: a matrix product over the chunk, then bias + LayerNorm + ReLU in place.
          for (std::size_t i = 1; i < L; ++i) {
            kernels::gemm_nt(rows, widths[i], widths[i - 1], h[i - 1].data(), wp[i], h[i].data());
            kernels::bias_ln_relu_inplace(h[i].data(), 0, rows, widths[i], bp[i], gp[i], bep[i],
                                          eps[i]);
          }
          const float* last = h[L - 1].data();
          for (std::size_t s = 0; s < chunk.num_segments; ++s) {
            float* o = outp + seg[s].group * cout;
            kernels::reduce_rows(last + seg[s].begin * cout, 0, seg[s].count, cout, take_max, o);
            if (!take_max) {
              const float inv = 1.f / static_cast<float>(seg[s].count);
              for (int c = 0; c < cout; ++c) o[c] *= inv;
            }
          }
        }
      });
  return out;
}

}  // namespace gears
