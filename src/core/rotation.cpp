/// @file
/// @brief Rotation conversions, slerp and geodesic distance.
#include "gears/core/rotation.hpp"

#include <Eigen/SVD>
#include <cmath>

namespace gears {

namespace {
Mat3d skew(const Vec3d& v) {
  Mat3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}
}  // namespace

Mat3d axis_angle_to_matrix(const Vec3d& aa) {
  const double angle = aa.norm();
  const Mat3d K = skew(aa);
  if (angle < 1e-8) return Mat3d::Identity() + K + 0.5 * K * K;  // Taylor expansion
  const double a = std::sin(angle) / angle;
  const double b = (1.0 - std::cos(angle)) / (angle * angle);
  return Mat3d::Identity() + a * K + b * K * K;
}

Vec3d matrix_to_axis_angle(const Mat3d& R) {
  // Through the quaternion: stable for all angles, including near π.
  return quaternion_to_axis_angle(Eigen::Quaterniond(R));
}

Eigen::Quaterniond axis_angle_to_quaternion(const Vec3d& aa) {
  const double angle = aa.norm();
  if (angle < 1e-12)
    return Eigen::Quaterniond(1.0, 0.5 * aa.x(), 0.5 * aa.y(), 0.5 * aa.z()).normalized();
  const Vec3d axis = aa / angle;
  const double s = std::sin(0.5 * angle);
  return Eigen::Quaterniond(std::cos(0.5 * angle), s * axis.x(), s * axis.y(), s * axis.z());
}

Vec3d quaternion_to_axis_angle(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() *= -1.0;  // angle in [0, π]
  const Vec3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v / std::max(q.w(), 1e-12);
  const double angle = 2.0 * std::atan2(s, q.w());
  return v / s * angle;
}

Eigen::Matrix<double, 6, 1> matrix_to_6d(const Mat3d& R) {
  Eigen::Matrix<double, 6, 1> d;
  d << R.col(0), R.col(1);
  return d;
}

Mat3d sixd_to_matrix(const Eigen::Matrix<double, 6, 1>& d6) {
  const Vec3d a1 = d6.head<3>(), a2 = d6.tail<3>();
  const Vec3d b1 = a1.normalized();
  const Vec3d b2 = (a2 - b1.dot(a2) * b1).normalized();
  Mat3d R;
  R << b1, b2, b1.cross(b2);
  return R;
}

Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t) {
  return a.normalized().slerp(t, b.normalized());  // Eigen takes the shorter arc
}

Vec3d slerp_axis_angle(const Vec3d& a, const Vec3d& b, double t) {
  return quaternion_to_axis_angle(
      slerp(axis_angle_to_quaternion(a), axis_angle_to_quaternion(b), t));
}

double geodesic_distance(const Mat3d& A, const Mat3d& B) {
  return matrix_to_axis_angle(A.transpose() * B).norm();
}

Mat3d orthonormalize(const Mat3d& M) {
  Eigen::JacobiSVD<Mat3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3d U = svd.matrixU();
  const Mat3d V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0) U.col(2) *= -1.0;
  return U * V.transpose();
}

bool is_rotation(const Mat3d& M, double tol) {
  const double err = (M.transpose() * M - Mat3d::Identity()).cwiseAbs().maxCoeff();
  return err <= tol && M.determinant() > 0;
}

Mat3d rotation_between(const Vec3d& a_in, const Vec3d& b_in) {
  const Vec3d a = a_in.normalized(), b = b_in.normalized();
  const Vec3d axis = a.cross(b);
  const double s = axis.norm(), c = a.dot(b);
  if (s < 1e-12) {
    if (c > 0) return Mat3d::Identity();
    // Opposite directions: a half turn about any axis orthogonal to a.
    Vec3d ortho = a.unitOrthogonal();
    return axis_angle_to_matrix(ortho * M_PI);
  }
  return axis_angle_to_matrix(axis / s * std::atan2(s, c));
}

}  // namespace gears
