/// @file
/// @brief Rigid transforms (rotation + translation) and their composition.
#pragma once

#include "gears/core/types.hpp"

namespace gears {

/// A rigid transform x ↦ R x + t.
struct RigidTransform {
  Mat3d R = Mat3d::Identity();
  Vec3d t = Vec3d::Zero();

  static RigidTransform identity() { return {}; }
  /// From a 4×4 homogeneous matrix (the bottom row is ignored).
  static RigidTransform from_matrix(const Eigen::Matrix4d& M);
  /// From axis-angle rotation and translation.
  static RigidTransform from_axis_angle(const Vec3d& aa, const Vec3d& t);

  Eigen::Matrix4d matrix() const;
  /// The inverse transform; R is orthonormal, so this is Rᵀ, not a general inverse.
  RigidTransform inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
  Vec3d apply(const Vec3d& x) const { return R * x + t; }
  /// Applies to every row of a #N by 3 point set.
  Points apply(const Points& P) const;
  /// Rotates (without translating) every row: for normals and directions.
  Points rotate(const Points& N) const;
  /// Composition: (this * other)(x) = this(other(x)).
  RigidTransform operator*(const RigidTransform& o) const { return {R * o.R, R * o.t + t}; }
};

}  // namespace gears
