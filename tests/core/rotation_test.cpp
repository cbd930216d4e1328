/// @file
/// @brief Rotation conversions: round trips, known values, slerp, geodesic distance.
#include "gears/core/rotation.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace gears;

namespace {
Vec3d random_axis_angle(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> n;
  std::uniform_real_distribution<double> u(0.0, max_angle);
  return Vec3d(n(rng), n(rng), n(rng)).normalized() * u(rng);
}
}  // namespace

TEST(Rotation, KnownQuarterTurnAboutZ) {
  const Mat3d R = axis_angle_to_matrix(Vec3d(0, 0, M_PI / 2));
  EXPECT_NEAR((R * Vec3d(1, 0, 0) - Vec3d(0, 1, 0)).norm(), 0.0, 1e-12);
}

TEST(Rotation, AxisAngleMatrixRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Vec3d aa = random_axis_angle(rng, M_PI - 1e-3);
    EXPECT_NEAR((matrix_to_axis_angle(axis_angle_to_matrix(aa)) - aa).norm(), 0.0, 1e-9);
  }
}

TEST(Rotation, NearPiAndNearZeroStayAccurate) {
  for (double angle : {1e-10, 1e-6, M_PI - 1e-7, M_PI}) {
    const Vec3d aa = Vec3d(1, 2, -1).normalized() * angle;
    const Mat3d R = axis_angle_to_matrix(aa);
    EXPECT_TRUE(is_rotation(R, 1e-12));
    EXPECT_NEAR((axis_angle_to_matrix(matrix_to_axis_angle(R)) - R).norm(), 0.0, 1e-9) << angle;
  }
}

TEST(Rotation, QuaternionAndSixDRoundTrip) {
  std::mt19937 rng(2);
  for (int i = 0; i < 200; ++i) {
    const Vec3d aa = random_axis_angle(rng, 3.0);
    const Mat3d R = axis_angle_to_matrix(aa);
    EXPECT_NEAR((quaternion_to_axis_angle(axis_angle_to_quaternion(aa)) - aa).norm(), 0, 1e-9);
    EXPECT_NEAR((sixd_to_matrix(matrix_to_6d(R)) - R).norm(), 0, 1e-12);
  }
}

TEST(Rotation, SlerpEndpointsAndMidpoint) {
  const Vec3d a(0, 0, 0), b(0, 0, 1.2);
  EXPECT_NEAR((slerp_axis_angle(a, b, 0.0) - a).norm(), 0, 1e-12);
  EXPECT_NEAR((slerp_axis_angle(a, b, 1.0) - b).norm(), 0, 1e-12);
  EXPECT_NEAR((slerp_axis_angle(a, b, 0.5) - Vec3d(0, 0, 0.6)).norm(), 0, 1e-12);
  // Midpoint is equidistant in geodesic distance for general rotations.
  const Vec3d c(0.3, -1.0, 0.5), d(-0.8, 0.2, 1.1);
  const Mat3d M = axis_angle_to_matrix(slerp_axis_angle(c, d, 0.5));
  EXPECT_NEAR(geodesic_distance(M, axis_angle_to_matrix(c)),
              geodesic_distance(M, axis_angle_to_matrix(d)), 1e-9);
}

TEST(Rotation, GeodesicDistanceKnownValue) {
  const Mat3d A = axis_angle_to_matrix(Vec3d(0.1, 0.2, 0.3));
  const Mat3d B = A * axis_angle_to_matrix(Vec3d(0.7, 0, 0));
  EXPECT_NEAR(geodesic_distance(A, B), 0.7, 1e-9);
  EXPECT_NEAR(geodesic_distance(A, A), 0.0, 1e-7);
}

TEST(Rotation, OrthonormalizeAndRotationBetween) {
  Mat3d M = axis_angle_to_matrix(Vec3d(0.4, 0.1, -0.2));
  M(0, 1) += 1e-3;
  EXPECT_FALSE(is_rotation(M, 1e-5));
  EXPECT_TRUE(is_rotation(orthonormalize(M), 1e-12));
  const Vec3d a(1, 0, 0), b = Vec3d(0.2, 0.9, -0.3).normalized();
  EXPECT_NEAR((rotation_between(a, b) * a - b).norm(), 0, 1e-12);
  EXPECT_NEAR((rotation_between(a, -a) * a + a).norm(), 0, 1e-12);
}
