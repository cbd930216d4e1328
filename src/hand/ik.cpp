/// @file
/// @brief Analytic IK of one frame (paper Eq. 3–4).
#include "gears/hand/ik.hpp"

#include <Eigen/SVD>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"

namespace gears {

namespace {

constexpr double kMinBone = 1e-6;  // metres

void check_input(const Points& joints, const Points& rest, int frame) {
  GEARS_CHECK(joints.rows() == kNumJoints, "IK: frame ", frame, " has ", joints.rows(),
              " joints, expected 21");
  GEARS_CHECK(rest.rows() == kNumJoints, "IK: the rest skeleton has ", rest.rows(),
              " joints, expected 21");
  for (int k = 0; k < kNumJoints; ++k)
    GEARS_CHECK(joints.row(k).allFinite(), "IK: joint ", k, " (", kJointNames[k], ") of frame ",
                frame, " is not finite");
  for (int k = 1; k < kNumJoints; ++k) {
    const int p = kJointParents[k];
    GEARS_CHECK((joints.row(k) - joints.row(p)).norm() >= kMinBone, "IK: the bone ", kJointNames[p],
                " -> ", kJointNames[k], " (joint ", k, ") of frame ", frame,
                " has zero length; two joints coincide");
    GEARS_CHECK((rest.row(k) - rest.row(p)).norm() >= kMinBone, "IK: the rest bone ",
                kJointNames[p], " -> ", kJointNames[k], " (joint ", k,
                ") has zero length; the hand model is degenerate");
  }
}

Mat4 frame_of(const Mat3d& R, const Vec3& t) {
  Mat4 T = Mat4::Identity();
  T.topLeftCorner<3, 3>() = R.cast<float>();
  T.topRightCorner<3, 1>() = t;
  return T;
}

}  // namespace

Mat3d palm_rotation(const Points& joints, const Points& rest, int frame) {
  Mat3d H = Mat3d::Zero();
  for (int k : kKnuckleJoints) {
    const Vec3d a = (rest.row(k) - rest.row(0)).transpose().cast<double>();
    const Vec3d b = (joints.row(k) - joints.row(0)).transpose().cast<double>();
    H += a * b.transpose();
  }
  Eigen::JacobiSVD<Mat3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  GEARS_CHECK(svd.singularValues()[1] > 1e-12 * std::max(1e-30, svd.singularValues()[0]),
              "IK: the wrist->knuckle bones of frame ", frame,
              " are collinear; the global rotation is undefined");
  const Mat3d& U = svd.matrixU();
  const Mat3d& V = svd.matrixV();
  Mat3d D = Mat3d::Identity();
  D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1.0 : 1.0;
  return V * D * U.transpose();
}

HandTheta IkResult::theta() const {
  HandTheta t;
  for (int k = 0; k < kNumSkinJoints; ++k)
    t.row(k) = matrix_to_axis_angle(rotations[k].cast<double>()).cast<float>().transpose();
  return t;
}

IkResult solve_ik(const Points& joints, const Points& rest, int frame) {
  check_input(joints, rest, frame);
  IkResult out;
  std::array<Mat3d, kNumJoints> G;  // global rotation of each joint's frame
  G[0] = palm_rotation(joints, rest, frame);
  out.rotations[0] = G[0].cast<float>();
  for (const auto& chain : kFingerChains) {
    // chain = wrist, three finger joints, tip: joint chain[i] rotates the bone to chain[i+1].
    for (int i = 1; i <= 3; ++i) {
      const int k = chain[i], c = chain[i + 1], p = chain[i - 1];
      const Vec3d bar = (rest.row(c) - rest.row(k)).transpose().cast<double>();
      const Vec3d target = (joints.row(c) - joints.row(k)).transpose().cast<double>();
      const Mat3d R = rotation_between(bar, G[p].transpose() * target);  // Eq. 3, zero twist
      G[k] = G[p] * R;
      out.rotations[k] = R.cast<float>();
    }
    G[chain[4]] = G[chain[3]];
  }
  for (int k = 0; k < kNumJoints; ++k)
    out.frames[k] = frame_of(G[k], joints.row(k).transpose());  // Eq. 4
  return out;
}

Points retarget_joints(const Points& joints, const Points& rest_from, const Points& rest_to,
                       int frame) {
  GEARS_CHECK(rest_to.rows() == kNumJoints, "retarget: the target rest skeleton has ",
              rest_to.rows(), " joints, expected 21");
  const IkResult ik = solve_ik(joints, rest_from, frame);
  Points out = joints;
  // Parents come before children in the joint order (kJointParents[k] < k).
  for (int k = 1; k < kNumJoints; ++k) {
    const int p = kJointParents[k];
    const Vec3 change =
        (rest_to.row(k) - rest_to.row(p) - rest_from.row(k) + rest_from.row(p)).transpose();
    out.row(k) = out.row(p) + joints.row(k) - joints.row(p) +
                 (ik.frames[p].topLeftCorner<3, 3>() * change).transpose();
  }
  return out;
}

Vec3 ik_translation(const Points& joints, const Points& rest) {
  // The global orientation turns about the shaped wrist, which therefore stays at rest(0).
  return (joints.row(0) - rest.row(0)).transpose();
}

}  // namespace gears
