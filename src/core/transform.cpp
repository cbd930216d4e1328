/// @file
/// @brief Rigid transforms.
#include "gears/core/transform.hpp"

#include "gears/core/rotation.hpp"

namespace gears {

RigidTransform RigidTransform::from_matrix(const Eigen::Matrix4d& M) {
  return {M.topLeftCorner<3, 3>(), M.topRightCorner<3, 1>()};
}

RigidTransform RigidTransform::from_axis_angle(const Vec3d& aa, const Vec3d& t) {
  return {axis_angle_to_matrix(aa), t};
}

Eigen::Matrix4d RigidTransform::matrix() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = R;
  M.topRightCorner<3, 1>() = t;
  return M;
}

Points RigidTransform::apply(const Points& P) const {
  const Mat3 Rf = R.cast<float>();
  const Eigen::RowVector3f tf = t.cast<float>().transpose();
  return (P * Rf.transpose()).rowwise() + tf;
}

Points RigidTransform::rotate(const Points& N) const {
  return N * R.cast<float>().transpose();
}

}  // namespace gears
