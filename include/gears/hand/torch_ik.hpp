/// @file
/// @brief Analytic IK (paper Eq. 3–4) on batches of frames with LibTorch, no autograd.
#pragma once

#include <torch/torch.h>

#include "gears/hand/hand_model.hpp"

namespace gears {

/// The `rest` of solve_ik_batched for the mean shape of `hand`: its rest skeleton, [21, 3].
torch::Tensor rest_skeleton_tensor(const HandModel& hand);

/// Result of the batched IK.
struct TorchIkResult {
  torch::Tensor rotations;  ///< [B, 16, 3, 3]: 0 global, 1–15 local (MANO order), zero twist
  torch::Tensor frames;     ///< [B, 21, 4, 4] template frames T_k (template → world)
};

/// How solve_ik_batched computes.
enum class IkBackend {
  kAuto,    ///< kEigen for CPU tensors, kTensor elsewhere
  kTensor,  ///< vectorised tensor ops (any device)
  kEigen,   ///< solve_ik per frame in a parallel loop (CPU; ~7× faster there than kTensor)
};

/// The same IK as solve_ik (ik.hpp) on B frames at once, in the dtype and on the device of
/// `joints`. joints [B, 21, 3]; rest [21, 3] or [B, 21, 3] (rest_skeleton of the hand).
/// Runs without autograd. Throws gears::Error naming the joint and frame (index into B) for a
/// non-finite joint, a bone shorter than 1e-6 m, or collinear palm bones.
TorchIkResult solve_ik_batched(const torch::Tensor& joints, const torch::Tensor& rest,
                               IkBackend backend = IkBackend::kAuto);

/// Minimal rotations taking directions a onto b ([..., 3] each, any length) → [..., 3, 3];
/// a half turn about an axis orthogonal to a when they are opposite.
torch::Tensor rotation_between_batched(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace gears
