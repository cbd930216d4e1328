/// @file
/// @brief Fused point-wise kernels; compiled for AVX-512, AVX2 and baseline x86-64 and chosen
/// at load time (GCC target_clones), so the binary stays portable without -march flags.
#include "kernels.hpp"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GEARS_CLONES \
  __attribute__((target_clones("arch=skylake-avx512", "arch=haswell", "default")))
#else
#define GEARS_CLONES
#endif

namespace gears::kernels {
namespace {

// Sums and squared deviations use 16 independent accumulators: without -ffast-math the compiler
// may not reorder a single float accumulator, and 16 lanes let it vectorise anyway.
constexpr int kLanes = 16;

inline void ln_relu_row(float* h, int c, const float* gamma, const float* beta, float eps) {
  float acc[kLanes] = {};
  int i = 0;
  for (; i + kLanes <= c; i += kLanes)
    for (int l = 0; l < kLanes; ++l) acc[l] += h[i + l];
  float sum = 0.f;
  for (; i < c; ++i) sum += h[i];
  for (int l = 0; l < kLanes; ++l) sum += acc[l];
  const float mean = sum / static_cast<float>(c);
  float acc2[kLanes] = {};
  i = 0;
  for (; i + kLanes <= c; i += kLanes)
    for (int l = 0; l < kLanes; ++l) {
      const float d = h[i + l] - mean;
      acc2[l] += d * d;
    }
  float sq = 0.f;
  for (; i < c; ++i) sq += (h[i] - mean) * (h[i] - mean);
  for (int l = 0; l < kLanes; ++l) sq += acc2[l];
  const float rstd = 1.f / std::sqrt(sq / static_cast<float>(c) + eps);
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
    ln_relu_row(o, cout, gamma, beta, eps);
  }
}

GEARS_CLONES
void bias_ln_relu_inplace(float* h, std::int64_t begin, std::int64_t end, int c, const float* bias,
                          const float* gamma, const float* beta, float eps) {
  for (std::int64_t r = begin; r < end; ++r) {
    float* row = h + r * c;
    if (bias)
      for (int i = 0; i < c; ++i) row[i] += bias[i];
    ln_relu_row(row, c, gamma, beta, eps);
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
