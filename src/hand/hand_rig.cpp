#include "gears/hand/hand_rig.hpp"

#include <algorithm>
#include <numeric>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

namespace {

/// Each vertex's four largest weights, renormalised, with their joints; a vertex with fewer
/// than four joints is padded with joint 0 at weight 0, as glTF asks.
void four_influences(const MatrixXfR& weights, SkinnedHandTrack& rig) {
  const Eigen::Index V = weights.rows(), J = weights.cols();
  rig.joint_ids.resize(V, 4);
  rig.joint_weights.resize(V, 4);
  std::vector<int> order(static_cast<size_t>(J));
  for (Eigen::Index v = 0; v < V; ++v) {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return weights(v, a) > weights(v, b); });
    // Largest first, so the positive weights among the four come first.
    int used = 0;
    float sum = 0.0f;
    while (used < 4 && weights(v, order[size_t(used)]) > 0.0f)
      sum += weights(v, order[size_t(used++)]);
    GEARS_CHECK(used > 0, "hand_rig: vertex ", v, " has no skinning weight");
    float kept = 0.0f;
    for (int i = 0; i < 4; ++i) {
      const float w = i < used ? weights(v, order[size_t(i)]) / sum : 0.0f;
      rig.joint_ids(v, i) = i < used ? order[size_t(i)] : 0;
      rig.joint_weights(v, i) = i + 1 == used ? 1.0f - kept : w;  // sums to 1 in float
      kept += w;
    }
  }
}

}  // namespace

SkinnedHandTrack hand_rig(const HandModel& model, const Sequence& seq, const std::string& name) {
  GEARS_CHECK(seq.has_hand_pose(), "hand_rig: the sequence has no hand pose (hand_orient, ",
              "hand_pose, hand_transl); a rig needs the hand's parameters, not its vertices");
  SkinnedHandTrack rig;
  rig.name = name;
  rig.rest_vertices = shaped_vertices(model, seq.hand_betas);
  rig.faces = model.faces;
  rig.rest_joints = model.J_regressor * rig.rest_vertices;
  rig.parents.assign(model.parents.begin(), model.parents.end());
  for (int j = 0; j < kNumSkinJoints; ++j) rig.joint_names.emplace_back(kJointNames[size_t(j)]);
  four_influences(model.weights, rig);
  const auto T = seq.hand_pose.rows();
  rig.rotations.resize(T, 3 * kNumSkinJoints);
  rig.rotations.leftCols(3) = seq.hand_orient;
  rig.rotations.rightCols(3 * (kNumSkinJoints - 1)) = seq.hand_pose;
  rig.translation = seq.hand_transl;
  return rig;
}

float rig_deviation(const SkinnedHandTrack& rig, const MatrixXfR& verts) {
  const auto V = rig.rest_vertices.rows();
  GEARS_CHECK(verts.rows() == rig.num_frames() && verts.cols() == 3 * V,
              "rig_deviation: ", verts.rows(), " by ", verts.cols(), " vertices for a rig of ",
              rig.num_frames(), " frames and ", V, " vertices");
  float worst = 0.0f;
  for (int t = 0; t < rig.num_frames(); ++t) {
    const Points model = Eigen::Map<const Points>(verts.row(t).data(), V, 3);
    worst = std::max(worst, (rig.skin(t) - model).rowwise().norm().maxCoeff());
  }
  return worst;
}

}  // namespace gears
