/// @file
/// @brief gemm_nt: oneDNN's sgemm when present in the process (LibTorch links it), else torch.
#include <dlfcn.h>
#include <torch/torch.h>

#include "kernels.hpp"

namespace gears::kernels {
namespace {

// dnnl_sgemm (oneDNN C API, row-major): C = alpha·op(A)·op(B) + beta·C. Looked up at run time
// so that gears builds without oneDNN headers and works with a LibTorch built without it.
using DnnlSgemm = int (*)(char, char, std::int64_t, std::int64_t, std::int64_t, float, const float*,
                          std::int64_t, const float*, std::int64_t, float, float*, std::int64_t);

DnnlSgemm dnnl_sgemm_fn() {
  static const DnnlSgemm fn = reinterpret_cast<DnnlSgemm>(dlsym(RTLD_DEFAULT, "dnnl_sgemm"));
  return fn;
}

}  // namespace

void gemm_nt(std::int64_t M, std::int64_t N, std::int64_t K, const float* a, const float* b,
             float* c) {
  if (const DnnlSgemm fn = dnnl_sgemm_fn()) {
    if (fn('N', 'T', M, N, K, 1.f, a, K, b, K, 0.f, c, N) == 0) return;
  }
  const torch::Tensor ta = torch::from_blob(const_cast<float*>(a), {M, K});
  const torch::Tensor tb = torch::from_blob(const_cast<float*>(b), {N, K});
  torch::Tensor tc = torch::from_blob(c, {M, N});
  torch::mm_out(tc, ta, tb.t());
}

}  // namespace gears::kernels
