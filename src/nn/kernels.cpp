/// @file
/// @brief Fused point-wise kernels; compiled for AVX-512, AVX2 and baseline x86-64 and chosen
/// at load time (GCC target_clones), so the binary stays portable without -march flags.
#include "kernels.hpp"

#include <algorithm>
#include <cmath>

// ISA levels, not CPU models: "arch=haswell" dispatches on __builtin_cpu_is, so an AMD EPYC
// with AVX-512 (this project's machine) ran the SSE2 clone.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GEARS_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define GEARS_CLONES
#endif

namespace gears::kernels {
namespace {

// Sums and squared deviations use 16 independent accumulators: without -ffast-math the compiler
// may not reorder a single float accumulator, and 16 lanes let it vectorise anyway.
constexpr int kLanes = 16;

/// Adds the bias (when given), then LayerNorm + ReLU in place: one pass for the sum and the
/// sum of squares (shifted by the row's first value, which keeps E[x²] − E[x]² accurate when
/// the mean is large against the spread), one to normalise.
template <bool kBias>
inline void bias_ln_relu_row(float* __restrict h, int c, const float* __restrict bias,
                             const float* __restrict gamma, const float* __restrict beta,
                             float eps) {
  const float shift = h[0] + (kBias ? bias[0] : 0.f);
  float acc[kLanes] = {}, acc2[kLanes] = {};
  int i = 0;
  for (; i + kLanes <= c; i += kLanes)
    for (int l = 0; l < kLanes; ++l) {
      const float v = h[i + l] + (kBias ? bias[i + l] : 0.f);
      h[i + l] = v;
      const float d = v - shift;
      acc[l] += d;
      acc2[l] += d * d;
    }
  float sum = 0.f, sq = 0.f;
  for (; i < c; ++i) {
    const float v = h[i] + (kBias ? bias[i] : 0.f);
    h[i] = v;
    sum += v - shift;
    sq += (v - shift) * (v - shift);
  }
  for (int l = 0; l < kLanes; ++l) sum += acc[l], sq += acc2[l];
  const float inv_c = 1.f / static_cast<float>(c);
  const float mean_d = sum * inv_c;
  const float var = std::max(0.f, sq * inv_c - mean_d * mean_d);
  const float mean = shift + mean_d, rstd = 1.f / std::sqrt(var + eps);
  for (i = 0; i < c; ++i) {
    const float v = (h[i] - mean) * rstd * gamma[i] + beta[i];
    h[i] = v > 0.f ? v : 0.f;
  }
}

}  // namespace

GEARS_CLONES
void small_linear_ln_relu(const float* x, std::int64_t x_stride, std::int64_t begin,
                          std::int64_t end, int cin, const float* wt, const float* bias,
                          const float* gamma, const float* beta, int cout, float eps, float* out) {
  for (std::int64_t r = begin; r < end; ++r) {
    const float* xr = x + r * x_stride;
    float* o = out + r * cout;
    for (int c = 0; c < cout; ++c) o[c] = bias[c];
    for (int k = 0; k < cin; ++k) {
      const float xv = xr[k];
      const float* w = wt + static_cast<std::int64_t>(k) * cout;
      for (int c = 0; c < cout; ++c) o[c] += xv * w[c];
    }
    bias_ln_relu_row<false>(o, cout, nullptr, gamma, beta, eps);
  }
}

GEARS_CLONES
void bias_ln_relu_inplace(float* h, std::int64_t begin, std::int64_t end, int c, const float* bias,
                          const float* gamma, const float* beta, float eps) {
  for (std::int64_t r = begin; r < end; ++r) {
    if (bias) {
      bias_ln_relu_row<true>(h + r * c, c, bias, gamma, beta, eps);
    } else {
      bias_ln_relu_row<false>(h + r * c, c, nullptr, gamma, beta, eps);
    }
  }
}

GEARS_CLONES
void reduce_rows(const float* h, std::int64_t begin, std::int64_t end, int c, bool is_max,
                 float* out) {
  if (is_max) {
    for (std::int64_t r = begin; r < end; ++r) {
      const float* row = h + r * c;
      for (int i = 0; i < c; ++i) out[i] = std::max(out[i], row[i]);
    }
  } else {
    for (std::int64_t r = begin; r < end; ++r) {
      const float* row = h + r * c;
      for (int i = 0; i < c; ++i) out[i] += row[i];
    }
  }
}

}  // namespace gears::kernels
