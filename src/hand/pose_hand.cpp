/// @file
/// @brief Eigen linear blend skinning of one hand (MANO convention).
#include "gears/hand/pose_hand.hpp"

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"

namespace gears {

namespace {

void check_betas(const HandModel& model, const Eigen::VectorXf& betas) {
  GEARS_CHECK(betas.size() <= model.num_betas(), "pose_hand: ", betas.size(),
              " shape coefficients given but the hand has ", model.num_betas());
}

}  // namespace

Points shaped_vertices(const HandModel& model, const Eigen::VectorXf& betas) {
  check_betas(model, betas);
  Points v = model.v_template;
  if (betas.size() > 0) {
    const Eigen::VectorXf d = model.shapedirs.leftCols(betas.size()) * betas;
    v += Eigen::Map<const Points>(d.data(), model.num_verts(), 3);
  }
  return v;
}

Points rest_skeleton(const HandModel& model, const Eigen::VectorXf& betas) {
  const Points v = shaped_vertices(model, betas);
  Points rest(kNumJoints, 3);
  rest.topRows(kNumSkinJoints) = model.J_regressor * v;
  for (int i = 0; i < kNumFingers; ++i) rest.row(kTipJoints[i]) = v.row(model.tip_vertex_ids[i]);
  return rest;
}

Eigen::VectorXf pose_feature(const std::array<Mat3, kNumSkinJoints>& rotations) {
  Eigen::VectorXf f(9 * (kNumSkinJoints - 1));
  for (int k = 1; k < kNumSkinJoints; ++k) {
    const Mat3 d = rotations[k] - Mat3::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) f[9 * (k - 1) + 3 * i + j] = d(i, j);
  }
  return f;
}

PosedHand pose_hand(const HandModel& model, const HandPose& pose) {
  const int V = model.num_verts();
  Points v = shaped_vertices(model, pose.betas);
  const Points J = model.J_regressor * v;

  std::array<Mat3, kNumSkinJoints> R;
  for (int k = 0; k < kNumSkinJoints; ++k)
    R[k] = axis_angle_to_matrix(pose.theta.row(k).transpose().cast<double>()).cast<float>();

  // Pose blend shapes act on the shaped rest mesh before skinning.
  if (model.posedirs.size() > 0) {
    const Eigen::VectorXf d = model.posedirs * pose_feature(R);
    v += Eigen::Map<const Points>(d.data(), V, 3);
  }

  // Forward kinematics: parents precede children in MANO's order.
  PosedHand out;
  std::array<Mat3, kNumSkinJoints> G;
  std::array<Vec3, kNumSkinJoints> t;
  for (int k = 0; k < kNumSkinJoints; ++k) {
    const int p = model.parents[k];
    if (p < 0) {
      G[k] = R[k];
      t[k] = J.row(k).transpose();
    } else {
      G[k] = G[p] * R[k];
      t[k] = t[p] + G[p] * (J.row(k) - J.row(p)).transpose();
    }
  }

  // Skinning with the transforms relative to the rest pose: A_k x = G_k (x − J_k) + t_k.
  Eigen::Matrix<float, kNumSkinJoints, 12, Eigen::RowMajor> A;
  for (int k = 0; k < kNumSkinJoints; ++k) {
    const Vec3 a = t[k] - G[k] * J.row(k).transpose();
    for (int r = 0; r < 3; ++r) {
      A.block<1, 3>(k, 4 * r) = G[k].row(r);
      A(k, 4 * r + 3) = a[r];
    }
  }
  const MatrixXfR T = model.weights * A;  // #V by 12, blended 3×4 transforms
  out.verts.resize(V, 3);
  for (int i = 0; i < V; ++i) {
    const Vec3 x = v.row(i).transpose();
    for (int r = 0; r < 3; ++r)
      out.verts(i, r) = T(i, 4 * r) * x[0] + T(i, 4 * r + 1) * x[1] + T(i, 4 * r + 2) * x[2] +
                        T(i, 4 * r + 3) + pose.transl[r];
  }

  out.joints.resize(kNumJoints, 3);
  for (int k = 0; k < kNumSkinJoints; ++k) {
    out.joints.row(k) = (t[k] + pose.transl).transpose();
    out.transforms[k].setIdentity();
    out.transforms[k].topLeftCorner<3, 3>() = G[k];
    out.transforms[k].topRightCorner<3, 1>() = t[k] + pose.transl;
  }
  for (int i = 0; i < kNumFingers; ++i)
    out.joints.row(kTipJoints[i]) = out.verts.row(model.tip_vertex_ids[i]);
  return out;
}

HandPose make_hand_pose(const Eigen::VectorXf& betas, const Vec3& orient,
                        const Eigen::Ref<const Eigen::VectorXf>& pose45, const Vec3& transl) {
  GEARS_CHECK(pose45.size() == 45, "make_hand_pose: ", pose45.size(),
              " pose values, expected 45 (15 joints × 3)");
  HandPose p;
  p.betas = betas;
  p.theta.row(0) = orient.transpose();
  for (int k = 0; k < 15; ++k) p.theta.row(k + 1) = pose45.segment<3>(3 * k).transpose();
  p.transl = transl;
  return p;
}

void HandMotion::set_frame(int t, const PosedHand& posed) {
  verts.row(t) = Eigen::Map<const Eigen::RowVectorXf>(posed.verts.data(), posed.verts.size());
  joints.row(t) = Eigen::Map<const Eigen::RowVectorXf>(posed.joints.data(), 63);
}

HandMotion pose_hand_motion(const HandModel& model, const Eigen::VectorXf& betas,
                            const Points& orient, const MatrixXfR& pose, const Points& transl) {
  const int T = static_cast<int>(orient.rows());
  GEARS_CHECK(pose.rows() == T && pose.cols() == 45 && transl.rows() == T,
              "pose_hand_motion: orient has ", T, " frames, pose ", pose.rows(), " by ",
              pose.cols(), " (expected ", T, " by 45), transl ", transl.rows());
  HandMotion m;
  m.joints.resize(T, 63);
  m.verts.resize(T, 3 * model.num_verts());
  for (int t = 0; t < T; ++t) {
    m.set_frame(
        t, pose_hand(model, make_hand_pose(betas, orient.row(t).transpose(),
                                           pose.row(t).transpose(), transl.row(t).transpose())));
  }
  return m;
}

}  // namespace gears
