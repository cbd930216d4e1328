/// @file
/// @brief Rotation conversions (axis-angle, matrix, quaternion, continuous 6D), slerp and
/// geodesic distance. Axis-angle in files, matrices inside, 6D where a network reads one.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "gears/core/types.hpp"

namespace gears {

/// Rodrigues' formula: axis-angle (direction = axis, norm = angle in radians) → 3×3 matrix.
Mat3d axis_angle_to_matrix(const Vec3d& aa);
/// Inverse of axis_angle_to_matrix; the angle is in [0, π]. Stable near 0 and π.
Vec3d matrix_to_axis_angle(const Mat3d& R);

/// Unit quaternion of an axis-angle vector.
Eigen::Quaterniond axis_angle_to_quaternion(const Vec3d& aa);
/// Axis-angle of a (not necessarily normalised) quaternion; the angle is in [0, π].
Vec3d quaternion_to_axis_angle(const Eigen::Quaterniond& q);

/// Continuous 6D representation (Zhou et al. 2019): the first two columns of R,
/// stacked as (r00, r10, r20, r01, r11, r21).
Eigen::Matrix<double, 6, 1> matrix_to_6d(const Mat3d& R);
/// Gram–Schmidt of the two 3-vectors of a 6D code back to a rotation matrix.
Mat3d sixd_to_matrix(const Eigen::Matrix<double, 6, 1>& d6);

/// Spherical linear interpolation of two rotations along the shorter arc, t in [0, 1].
Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t);
/// Slerp of two axis-angle rotations, returned as axis-angle.
Vec3d slerp_axis_angle(const Vec3d& a, const Vec3d& b, double t);

/// Geodesic distance (radians, in [0, π]) between two rotation matrices.
double geodesic_distance(const Mat3d& A, const Mat3d& B);

/// Projects a near-rotation matrix onto SO(3) (closest rotation in Frobenius norm, via SVD).
Mat3d orthonormalize(const Mat3d& M);

/// True when M is a rotation within tol: ‖MᵀM − I‖∞ ≤ tol and det M > 0.
bool is_rotation(const Mat3d& M, double tol = 1e-4);

/// Minimal rotation taking unit direction a onto unit direction b (zero twist about either).
Mat3d rotation_between(const Vec3d& a, const Vec3d& b);

}  // namespace gears
