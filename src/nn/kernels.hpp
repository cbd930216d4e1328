/// @file
/// @brief Fused point-wise kernels for the PointNets' inference path (no LibTorch here): a
/// narrow Linear fused with LayerNorm + ReLU, and an in-place LayerNorm + ReLU, over row ranges.
#pragma once

#include <cstdint>

namespace gears::kernels {

/// out[r, :] = ReLU(LayerNorm(x[r, :cin] · wt + bias)) for r in [begin, end).
/// x: rows with stride x_stride; wt: [cin, cout] (the Linear weight transposed); out: [rows, cout].
void small_linear_ln_relu(const float* x, std::int64_t x_stride, std::int64_t begin,
                          std::int64_t end, int cin, const float* wt, const float* bias,
                          const float* gamma, const float* beta, int cout, float eps, float* out);

/// h[r, :] = ReLU(LayerNorm(h[r, :] + bias)) in place for r in [begin, end); h: [rows, c].
/// bias may be null (then it is not added).
void bias_ln_relu_inplace(float* h, std::int64_t begin, std::int64_t end, int c, const float* bias,
                          const float* gamma, const float* beta, float eps);

/// out[c] = max(out[c], max_r h[r, c]) over r in [begin, end) when is_max, else the sum;
/// h: [rows, c]. out must be initialised (−inf for max, 0 for sum).
void reduce_rows(const float* h, std::int64_t begin, std::int64_t end, int c, bool is_max,
                 float* out);

/// c[m, n] = Σ_k a[m, k] · b[n, k] (row-major a [M,K], b [N,K], c [M,N]): a Linear without bias.
/// Single-threaded when called inside a parallel region. Uses oneDNN's sgemm when LibTorch
/// loaded it (its JIT kernels know the CPU), else the BLAS LibTorch uses.
void gemm_nt(std::int64_t M, std::int64_t N, std::int64_t K, const float* a, const float* b,
             float* c);

}  // namespace gears::kernels
