/// @file
/// @brief Batched analytic IK (paper Eq. 3–4): Kabsch for the palm, swing-only finger joints.
#include "gears/hand/torch_ik.hpp"

#include <ATen/Parallel.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <atomic>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/types.hpp"
#include "gears/hand/ik.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

torch::Tensor rest_skeleton_tensor(const HandModel& hand) {
  const Points rest = rest_skeleton(hand, Eigen::VectorXf::Zero(hand.num_betas()));
  return torch::from_blob(const_cast<float*>(rest.data()), {21, 3}).clone();
}

namespace {

using torch::indexing::Slice;

const std::vector<int64_t> kKnuckles = {1, 4, 7, 10, 13};
/// Joints of each level of the finger chains (index, middle, pinky, ring, thumb), and their
/// children: level 3's children are the tips.
const std::array<std::vector<int64_t>, 3> kLevelJoints = {{
    {1, 4, 7, 10, 13},
    {2, 5, 8, 11, 14},
    {3, 6, 9, 12, 15},
}};
const std::array<std::vector<int64_t>, 3> kLevelChildren = {{
    {2, 5, 8, 11, 14},
    {3, 6, 9, 12, 15},
    {17, 18, 20, 19, 16},
}};
/// Position of every joint in the concatenation [wrist, level 1, level 2, level 3, tips
/// (ordered as kLevelChildren[2])].
std::vector<int64_t> unlevel() {
  std::vector<int64_t> inv(kNumJoints);
  inv[0] = 0;
  for (int l = 0; l < 3; ++l)
    for (int i = 0; i < 5; ++i) inv[kLevelJoints[l][i]] = 1 + 5 * l + i;
  for (int i = 0; i < 5; ++i) inv[kLevelChildren[2][i]] = 16 + i;
  return inv;
}

torch::Tensor idx(const std::vector<int64_t>& v, const torch::Device& d) {
  return torch::tensor(v, torch::kLong).to(d);
}

void check(const torch::Tensor& joints, const torch::Tensor& rest) {
  // Find the first offending (frame, joint) only when something is wrong: one reduction.
  const auto finite = torch::isfinite(joints).all(-1);  // [B, 21]
  if (!finite.all().item<bool>()) {
    const auto bad = torch::nonzero(finite.logical_not())[0];
    const int64_t b = bad[0].item<int64_t>(), k = bad[1].item<int64_t>();
    GEARS_FAIL("IK: joint ", k, " (", kJointNames[k], ") of frame ", b, " is not finite");
  }
  std::vector<int64_t> child(kNumJoints - 1), parent(kNumJoints - 1);
  for (int k = 1; k < kNumJoints; ++k) {
    child[k - 1] = k;
    parent[k - 1] = kJointParents[k];
  }
  const auto ci = idx(child, joints.device()), pi = idx(parent, joints.device());
  auto bone_len = [&](const torch::Tensor& j) {
    return (j.index_select(1, ci) - j.index_select(1, pi)).norm(2, -1);  // [B, 20]
  };
  const auto short_bone = bone_len(joints) < 1e-6;
  if (short_bone.any().item<bool>()) {
    const auto bad = torch::nonzero(short_bone)[0];
    const int64_t b = bad[0].item<int64_t>(), k = bad[1].item<int64_t>() + 1;
    GEARS_FAIL("IK: the bone ", kJointNames[kJointParents[k]], " -> ", kJointNames[k], " (joint ",
               k, ") of frame ", b, " has zero length; two joints coincide");
  }
  const auto short_rest = bone_len(rest) < 1e-6;
  if (short_rest.any().item<bool>()) {
    const int64_t k = torch::nonzero(short_rest)[0][1].item<int64_t>() + 1;
    GEARS_FAIL("IK: the rest bone ", kJointNames[kJointParents[k]], " -> ", kJointNames[k],
               " (joint ", k, ") has zero length; the hand model is degenerate");
  }
}

torch::Tensor skew(const torch::Tensor& v) {
  const auto x = v.select(-1, 0), y = v.select(-1, 1), z = v.select(-1, 2);
  const auto o = torch::zeros_like(x);
  auto sizes = v.sizes().vec();
  sizes.back() = 3;
  sizes.push_back(3);
  return torch::stack({o, -z, y, z, o, -x, -y, x, o}, -1).view(sizes);
}

/// Product of stacks of 3×3 matrices by broadcasting (cheaper than a GEMM per pair).
torch::Tensor mat3_mul(const torch::Tensor& A, const torch::Tensor& B) {
  return (A.unsqueeze(-1) * B.unsqueeze(-3)).sum(-2);
}

[[noreturn]] void collinear_error(int64_t frame) {
  GEARS_FAIL("IK: the wrist->knuckle bones of frame ", frame,
             " are collinear; the global rotation is undefined");
}

/// Rotations maximising tr(R H) for H [B, 3, 3]. On the CPU a loop of Eigen 3×3 SVDs (about
/// 1 µs each; LibTorch's batched LAPACK SVD costs ~20× more), elsewhere torch::linalg_svd.
torch::Tensor kabsch(const torch::Tensor& H) {
  const int64_t B = H.size(0);
  if (H.device().is_cpu()) {
    const auto Hd = H.to(torch::kFloat64).contiguous();
    auto out = torch::empty({B, 3, 3}, Hd.options());
    const double* h = Hd.data_ptr<double>();
    double* o = out.data_ptr<double>();
    std::atomic<int64_t> bad{-1};
    at::parallel_for(0, B, 64, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Hi(h + 9 * i);
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(Hi, Eigen::ComputeFullU | Eigen::ComputeFullV);
        if (!(svd.singularValues()[1] > 1e-12 * std::max(1e-30, svd.singularValues()[0]))) {
          int64_t expected = -1;
          bad.compare_exchange_strong(expected, i);
          continue;
        }
        const Eigen::Matrix3d& U = svd.matrixU();
        const Eigen::Matrix3d& V = svd.matrixV();
        Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
        D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1.0 : 1.0;
        Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(o + 9 * i) = V * D * U.transpose();
      }
    });
    if (bad.load() >= 0) collinear_error(bad.load());
    return out.to(H.scalar_type());
  }
  const auto svd = torch::linalg_svd(H, /*full_matrices=*/false, c10::nullopt);
  const auto& U = std::get<0>(svd);
  const auto& S = std::get<1>(svd);
  const auto V = std::get<2>(svd).transpose(1, 2);
  const auto collinear = S.select(1, 1) <= 1e-12 * S.select(1, 0).clamp_min(1e-30);
  if (collinear.any().item<bool>())
    collinear_error(torch::nonzero(collinear)[0][0].item<int64_t>());
  const auto det = torch::linalg_det(V.matmul(U.transpose(1, 2)));
  auto sign = torch::ones({B, 3}, H.options());
  sign.index_put_({Slice(), 2},
                  torch::where(det < 0, -torch::ones_like(det), torch::ones_like(det)));
  return (V * sign.unsqueeze(1)).matmul(U.transpose(1, 2));
}

}  // namespace

torch::Tensor rotation_between_batched(const torch::Tensor& a_in, const torch::Tensor& b_in) {
  const auto a = a_in / a_in.norm(2, -1, true);
  const auto b = b_in / b_in.norm(2, -1, true);
  const auto v = torch::cross(a, b, -1);
  const auto c = (a * b).sum(-1, true).unsqueeze(-1);  // [..., 1, 1]
  const auto eye = torch::eye(3, a.options());
  // R = I + [v]x + [v]x² / (1 + c), with [v]x² = v vᵀ − |v|² I.
  const auto vv = v.unsqueeze(-1) * v.unsqueeze(-2);
  const auto K2 = vv - (v * v).sum(-1, true).unsqueeze(-1) * eye;
  const auto opposite = (1.0 + c) < 1e-8;
  const auto denom = torch::where(opposite, torch::ones_like(c), 1.0 + c);
  const auto R = eye + skew(v) + K2 / denom;
  if (!opposite.any().item<bool>()) return R;
  // Opposite directions: a half turn 2uuᵀ − I about a unit u ⟂ a.
  const auto ex = torch::zeros_like(a).index_put_({"...", 0}, 1.0);
  const auto ey = torch::zeros_like(a).index_put_({"...", 1}, 1.0);
  const auto ux = torch::cross(a, ex, -1), uy = torch::cross(a, ey, -1);
  auto u = torch::where(ux.norm(2, -1, true) > 0.5, ux, uy);
  u = u / u.norm(2, -1, true);
  const auto flip = 2.0 * u.unsqueeze(-1) * u.unsqueeze(-2) - eye;
  return torch::where(opposite, flip, R);
}

namespace {

/// The per-frame Eigen solver over a batch of CPU frames.
TorchIkResult solve_ik_eigen(const torch::Tensor& joints_in, const torch::Tensor& rest) {
  const int64_t B = joints_in.size(0);
  const auto joints = joints_in.to(torch::kFloat32).contiguous();
  const auto rest_f = rest.to(torch::kFloat32).contiguous();  // [B, 21, 3]
  auto rot = torch::empty({B, kNumSkinJoints, 3, 3}, torch::kFloat32);
  auto frames = torch::empty({B, kNumJoints, 4, 4}, torch::kFloat32);
  const float* jp = joints.data_ptr<float>();
  const float* rp = rest_f.data_ptr<float>();
  float* ro = rot.data_ptr<float>();
  float* fo = frames.data_ptr<float>();
  const int64_t rest_stride = rest_f.size(0) == 1 ? 0 : kNumJoints * 3;
  // Errors are rethrown on the calling thread, the first frame's first.
  std::vector<std::string> errors(static_cast<size_t>(B));
  at::parallel_for(0, B, 16, [&](int64_t begin, int64_t end) {
    for (int64_t b = begin; b < end; ++b) {
      try {
        const Points j = Eigen::Map<const Points>(jp + b * kNumJoints * 3, kNumJoints, 3);
        const Points r = Eigen::Map<const Points>(rp + b * rest_stride, kNumJoints, 3);
        const IkResult ik = solve_ik(j, r, static_cast<int>(b));
        for (int k = 0; k < kNumSkinJoints; ++k)
          Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(ro + (b * kNumSkinJoints + k) *
                                                                           9) = ik.rotations[k];
        for (int k = 0; k < kNumJoints; ++k)
          Eigen::Map<Eigen::Matrix<float, 4, 4, Eigen::RowMajor>>(fo + (b * kNumJoints + k) * 16) =
              ik.frames[k];
      } catch (const Error& e) {
        errors[static_cast<size_t>(b)] = e.what();
      }
    }
  });
  for (const auto& e : errors)
    if (!e.empty()) throw Error(e);
  TorchIkResult out;
  out.rotations = rot.to(joints_in.scalar_type());
  out.frames = frames.to(joints_in.scalar_type());
  return out;
}

}  // namespace

TorchIkResult solve_ik_batched(const torch::Tensor& joints_in, const torch::Tensor& rest_in,
                               IkBackend backend) {
  torch::NoGradGuard no_grad;
  GEARS_CHECK(joints_in.dim() == 3 && joints_in.size(1) == kNumJoints && joints_in.size(2) == 3,
              "IK: joints must be [B,21,3]");
  const int64_t B = joints_in.size(0);
  // Double inside: the minimal rotation loses float precision for nearly opposite bones.
  const auto joints = joints_in.to(torch::kFloat64).contiguous();
  auto rest = rest_in.to(joints.options());
  if (rest.dim() == 2) rest = rest.unsqueeze(0).expand({B, kNumJoints, 3});
  GEARS_CHECK(
      rest.dim() == 3 && rest.size(0) == B && rest.size(1) == kNumJoints && rest.size(2) == 3,
      "IK: rest must be [21,3] or [B,21,3] with B = ", B);
  if (backend == IkBackend::kAuto)
    backend = joints_in.device().is_cpu() ? IkBackend::kEigen : IkBackend::kTensor;
  if (backend == IkBackend::kEigen && B > 0) {
    GEARS_CHECK(joints_in.device().is_cpu(), "IK: the Eigen backend needs CPU tensors");
    return solve_ik_eigen(joints_in, rest);
  }
  TorchIkResult out;
  if (B == 0) {
    out.rotations = torch::zeros({0, kNumSkinJoints, 3, 3}, joints_in.options());
    out.frames = torch::zeros({0, kNumJoints, 4, 4}, joints_in.options());
    return out;
  }
  check(joints, rest);
  const auto dev = joints.device();

  // Global rotation: Kabsch over the wrist→knuckle bones, R = V diag(1, 1, det) Uᵀ.
  const auto kn = idx(kKnuckles, dev);
  const auto a = rest.index_select(1, kn) - rest.index({Slice(), Slice(0, 1)});
  const auto b = joints.index_select(1, kn) - joints.index({Slice(), Slice(0, 1)});
  const auto H = (a.unsqueeze(-1) * b.unsqueeze(-2)).sum(1);  // [B, 3, 3] = Σ a bᵀ
  const auto G0 = kabsch(H);
  // Finger joints level by level (Eq. 3): R_k takes the template bone onto the target bone
  // expressed in the parent's frame, G_k = G_pa R_k.
  std::vector<torch::Tensor> locals = {G0.unsqueeze(1)}, globals = {G0.unsqueeze(1)};
  torch::Tensor Gp = G0.unsqueeze(1).expand({B, 5, 3, 3});
  for (int l = 0; l < 3; ++l) {
    const auto k = idx(kLevelJoints[l], dev), c = idx(kLevelChildren[l], dev);
    const auto bar = rest.index_select(1, c) - rest.index_select(1, k);
    const auto target = joints.index_select(1, c) - joints.index_select(1, k);
    const auto local = (Gp * target.unsqueeze(-1)).sum(-2);  // G_paᵀ · target
    const auto R = rotation_between_batched(bar, local);
    Gp = mat3_mul(Gp, R);
    locals.push_back(R);
    globals.push_back(Gp);
  }
  globals.push_back(Gp);  // a tip's frame carries its parent's rotation

  std::vector<int64_t> inv = unlevel();
  out.rotations = torch::cat(locals, 1).index_select(
      1, idx(std::vector<int64_t>(inv.begin(), inv.begin() + kNumSkinJoints), dev));
  const auto G = torch::cat(globals, 1).index_select(1, idx(inv, dev));  // [B, 21, 3, 3]
  const auto top = torch::cat({G, joints.unsqueeze(-1)}, -1);            // Eq. 4
  auto bottom = torch::zeros({B, kNumJoints, 1, 4}, joints.options());
  bottom.index_put_({"...", 3}, 1.0);
  out.frames = torch::cat({top, bottom}, -2).to(joints_in.scalar_type());
  out.rotations = out.rotations.to(joints_in.scalar_type());
  return out;
}

}  // namespace gears
