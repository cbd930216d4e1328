/// @file
/// @brief closest_point_on_triangle against dense sampling, known regions and degenerate input.
#include "gears/geometry/closest_point_triangle.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace gears;

TEST(ClosestPointTriangle, KnownRegions) {
  const Vec3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto cp = [&](const Vec3d& p) { return closest_point_on_triangle(p, a, b, c); };
  EXPECT_NEAR((cp({0.2, 0.2, 5}).point - Vec3d(0.2, 0.2, 0)).norm(), 0, 1e-12);  // face
  EXPECT_NEAR((cp({-1, -1, 0}).point - a).norm(), 0, 1e-12);                     // corner a
  EXPECT_NEAR((cp({3, -1, 1}).point - b).norm(), 0, 1e-12);                      // corner b
  EXPECT_NEAR((cp({-1, 4, 0}).point - c).norm(), 0, 1e-12);                      // corner c
  EXPECT_NEAR((cp({0.5, -2, 0}).point - Vec3d(0.5, 0, 0)).norm(), 0, 1e-12);     // edge ab
  EXPECT_NEAR((cp({-2, 0.5, 0}).point - Vec3d(0, 0.5, 0)).norm(), 0, 1e-12);     // edge ac
  EXPECT_NEAR((cp({1, 1, 0}).point - Vec3d(0.5, 0.5, 0)).norm(), 0, 1e-12);      // edge bc
  const TrianglePoint f = cp({0.2, 0.3, -1});
  EXPECT_NEAR((f.barycentric - Vec3d(0.5, 0.2, 0.3)).norm(), 0, 1e-12);
}

TEST(ClosestPointTriangle, MatchesDenseSampling) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n;
  for (int t = 0; t < 200; ++t) {
    const Vec3d a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng)), c(n(rng), n(rng), n(rng));
    const Vec3d p = 2 * Vec3d(n(rng), n(rng), n(rng));
    const TrianglePoint tp = closest_point_on_triangle(p, a, b, c);
    EXPECT_NEAR(tp.barycentric.sum(), 1.0, 1e-12);
    EXPECT_GE(tp.barycentric.minCoeff(), -1e-12);
    EXPECT_NEAR(
        (tp.barycentric[0] * a + tp.barycentric[1] * b + tp.barycentric[2] * c - tp.point).norm(),
        0, 1e-9);
    double best = 1e300;
    const int m = 200;
    for (int i = 0; i <= m; ++i) {
      for (int j = 0; i + j <= m; ++j) {
        const double u = double(i) / m, v = double(j) / m;
        best = std::min(best, (a + u * (b - a) + v * (c - a) - p).norm());
      }
    }
    const double got = (tp.point - p).norm();
    EXPECT_LE(got, best + 1e-12);  // never worse than any sample
    EXPECT_GE(got, best - 0.02 * (b - a).norm() - 0.02 * (c - a).norm());  // grid resolution
  }
}

TEST(ClosestPointTriangle, DegenerateTriangles) {
  // Collinear: the closest point is on the segment from (0,0,0) to (2,0,0).
  const TrianglePoint s = closest_point_on_triangle({3, 1, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  EXPECT_NEAR((s.point - Vec3d(2, 0, 0)).norm(), 0, 1e-12);
  // All three corners equal.
  const TrianglePoint z = closest_point_on_triangle({1, 1, 1}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0});
  EXPECT_NEAR(z.point.norm(), 0, 1e-12);
  EXPECT_NEAR(z.barycentric.sum(), 1.0, 1e-12);
}
