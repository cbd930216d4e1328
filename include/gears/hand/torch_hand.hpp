/// @file
/// @brief Batched, differentiable hand posing with LibTorch (the same LBS as pose_hand).
#pragma once

#include <torch/torch.h>

#include <array>
#include <utility>

#include "gears/hand/hand_model.hpp"

namespace gears {

/// Rodrigues' formula on tensors: axis-angle [..., 3] → rotation matrices [..., 3, 3].
/// Smooth everywhere (Taylor series near zero), so gradients at the zero pose are exact.
torch::Tensor batch_rodrigues(const torch::Tensor& aa);

/// Outputs of TorchHand::forward.
struct TorchHandOutput {
  torch::Tensor verts;       ///< [B, V, 3]
  torch::Tensor joints;      ///< [B, 21, 3], DESIGN §3 order
  torch::Tensor transforms;  ///< [B, 16, 4, 4] world joint frames (rotation, joint position)
};

/// A HandModel as registered buffers (float32; `->to(torch::kFloat64)` for double). Posing is
/// differentiable in betas, theta and transl. MANO/smplx convention: vertices = LBS(β, θ) +
/// transl, pose blend shapes on (R − I) of the 15 local joints.
class TorchHandImpl : public torch::nn::Module {
 public:
  explicit TorchHandImpl(const HandModel& model);

  /// betas [B, S'] (S' ≤ S; S' = 0 allowed), theta [B, 16, 3] axis-angle (row 0 global
  /// orientation about the shaped wrist, rows 1–15 local, MANO order), transl [B, 3].
  TorchHandOutput forward(const torch::Tensor& betas, const torch::Tensor& theta,
                          const torch::Tensor& transl);

  /// Joints only, [B, 21, 3]: skins just the 5 tip vertices, so it costs O(B) instead of
  /// O(B·V). Same values as forward(...).joints. The fitting loop uses it.
  torch::Tensor joints(const torch::Tensor& betas, const torch::Tensor& theta,
                       const torch::Tensor& transl);

  /// Joints [B, 21, 3] and posed vertices at (frame, vertex) pairs: row p of the second
  /// tensor [P, 3] is vertex `vertex_ids`[p] in frame `frame_ids`[p] (both int64 [P], CPU).
  /// Skins the tips and those pairs alone, each with its nonzero skinning weights, so it costs
  /// O(B + P), in one autograd node of plain loops (the hand must be on the CPU). The fit's
  /// penetration term reads the pairs near the object this way.
  std::pair<torch::Tensor, torch::Tensor> joints_and_vertices_at(const torch::Tensor& frame_ids,
                                                                 const torch::Tensor& vertex_ids,
                                                                 const torch::Tensor& betas,
                                                                 const torch::Tensor& theta,
                                                                 const torch::Tensor& transl);

  /// PCA pose space (needs hands_components). Uses smplx's default flat_hand_mean = false:
  /// local pose = hands_mean + coeffs · hands_components[:N], so zero coefficients give the
  /// mean pose. pca [B, N] (N ≤ number of components) → local pose [B, 45].
  torch::Tensor pca_to_pose(const torch::Tensor& pca) const;
  /// forward() with the local pose given as PCA coefficients: orient [B, 3], pca [B, N].
  TorchHandOutput forward_pca(const torch::Tensor& betas, const torch::Tensor& orient,
                              const torch::Tensor& pca, const torch::Tensor& transl);

  /// Shaped rest joints [B, 16, 3] = J_regressor (v_template + shapedirs β).
  torch::Tensor rest_joints(const torch::Tensor& betas) const;
  /// Shaped rest skeleton [B, 21, 3]: rest joints and the shaped tip vertices (the IK
  /// template {j̄_k} of paper Eq. 3).
  torch::Tensor rest_skeleton(const torch::Tensor& betas) const;

  int num_betas() const { return m_num_betas; }
  int num_verts() const { return m_num_verts; }
  bool has_pca() const { return m_has_pca; }
  /// Joint limits [45, 2] (min, max) or an undefined tensor when the model has none.
  const torch::Tensor& joint_limits() const { return m_joint_limits; }
  /// Faces [F, 3] int64, on the CPU.
  const torch::Tensor& faces() const { return m_faces; }

 private:
  /// Buffers of one vertex set (all vertices, or only the tips).
  struct VertexSet {
    torch::Tensor v_template;  ///< [N, 3]
    torch::Tensor shapedirs;   ///< [3N, S]
    torch::Tensor posedirs;    ///< [3N, 135]
    torch::Tensor weights;     ///< [N, 16]
  };
  /// The buffers of the vertices `ids` (int64 [K]), taken from all vertices.
  VertexSet select(const torch::Tensor& ids) const;
  /// The 21 joints [B, 21, 3]: the 16 joint positions of `transforms` [B, 16, 4, 4], then the
  /// 5 posed tip vertices `tips` [B, 5, 3].
  static torch::Tensor skeleton_and_tips(const torch::Tensor& transforms,
                                         const torch::Tensor& tips);
  /// Forward kinematics of a batch: what skinning needs of the joints.
  struct Kinematics {
    torch::Tensor R;  ///< [B, 16, 3, 3] local rotations (Rodrigues of theta)
    torch::Tensor J;  ///< [B, 16, 3] shaped rest joints
    torch::Tensor G;  ///< [B, 16, 3, 3] world rotations
    torch::Tensor t;  ///< [B, 16, 3] posed joint positions, before transl
    torch::Tensor A;  ///< [B, 16, 12] rest → posed transforms x ↦ G (x − J) + t, row-major 3×4
  };
  Kinematics kinematics(const torch::Tensor& betas, const torch::Tensor& theta) const;
  /// World joint frames [B, 16, 4, 4] (rotation, joint position + transl).
  static torch::Tensor world_transforms(const Kinematics& k, const torch::Tensor& transl);
  /// LBS of one vertex set, [B, N, 3].
  torch::Tensor skin(const VertexSet& set, const torch::Tensor& betas, const Kinematics& k,
                     const torch::Tensor& transl) const;
  void check_inputs(const torch::Tensor& betas, const torch::Tensor& theta,
                    const torch::Tensor& transl) const;
  /// What the joints node of torch_hand.cpp (HandJoints) reads, for the first `num_betas`
  /// shape components: rest-joint template [16, 3] and shape directions [48, S'], the tips'
  /// template [5, 3], shape directions [15, S'], pose directions [15, 135] (zero elements
  /// without pose blend shapes) and skinning weights [5, 16].
  std::array<torch::Tensor, 6> joint_buffers(int64_t num_betas) const;

  int m_num_betas = 0;
  int m_num_verts = 0;
  bool m_has_pca = false;
  bool m_has_posedirs = false;
  VertexSet m_all, m_tips;
  /// Each vertex's nonzero skinning weights (K = the most any vertex has; unused slots weigh
  /// 0 on joint 0): joints int64 [V, K] (unregistered, as to(dtype) would make it float) and
  /// weights [V, K].
  torch::Tensor m_weight_joints, m_weight_values;
  torch::Tensor m_J_template;   ///< [16, 3] J_regressor · v_template
  torch::Tensor m_J_shapedirs;  ///< [48, S] J_regressor applied to each shape direction
  torch::Tensor m_hands_components, m_hands_mean, m_joint_limits, m_faces, m_tip_ids;
};
TORCH_MODULE(TorchHand);

}  // namespace gears
