/// @file
/// @brief Surface sampling: density ∝ area, determinism, points on faces, face normals.
#include "gears/geometry/sample_surface.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gears/core/error.hpp"
#include "gears/geometry/closest_point_triangle.hpp"
#include "gears/geometry/primitives.hpp"

using namespace gears;

namespace {
/// Two disjoint triangles: face 0 of area 0.5, face 1 of area 1.5 (ratio 1:3).
TriangleMesh two_triangles() {
  Points v(6, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0,  //
      0, 0, 1, 0, 3, 1, 1, 0, 1;
  Faces f(2, 3);
  f << 0, 1, 2, 3, 4, 5;
  return {v, f};
}
}  // namespace

TEST(SampleSurface, DensityProportionalToArea) {
  const TriangleMesh m = two_triangles();
  const int n = 40000;
  const SurfaceSamples s = sample_surface(m, n, 7);
  const int on_big = static_cast<int>((s.face_ids.array() == 1).count());
  // Binomial(n, 3/4): standard deviation sqrt(n p (1-p)) ≈ 87; allow 5 sigma.
  const double sigma = std::sqrt(n * 0.75 * 0.25);
  EXPECT_NEAR(on_big, 0.75 * n, 5 * sigma);
}

TEST(SampleSurface, UniformWithinATriangle) {
  // Within the unit right triangle, the sub-triangle x + y < 1/2 holds a quarter of the area.
  Points v(3, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Faces f(1, 3);
  f << 0, 1, 2;
  const int n = 40000;
  const SurfaceSamples s = sample_surface({v, f}, n, 3);
  const int near = static_cast<int>(((s.points.col(0) + s.points.col(1)).array() < 0.5f).count());
  EXPECT_NEAR(near, 0.25 * n, 5 * std::sqrt(n * 0.25 * 0.75));
  // And it is symmetric in x and y.
  EXPECT_NEAR(s.points.col(0).mean(), 1.0 / 3, 0.01);
  EXPECT_NEAR(s.points.col(1).mean(), 1.0 / 3, 0.01);
}

TEST(SampleSurface, DeterministicPerSeed) {
  const TriangleMesh m = icosphere(0.05f, 3);
  const SurfaceSamples a = sample_surface(m, 2000, 42);
  const SurfaceSamples b = sample_surface(m, 2000, 42);
  const SurfaceSamples c = sample_surface(m, 2000, 43);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.face_ids, b.face_ids);
  EXPECT_NE(a.points, c.points);
}

TEST(SampleSurface, FixedValuesAcrossPlatforms) {
  // The mapping from mt19937_64 is our own, so the first sample is a platform-independent
  // function of the seed: its face is the one the first 64-bit draw selects by area.
  const TriangleMesh m = two_triangles();
  std::mt19937_64 rng(11);
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0;
  const SurfaceSamples s = sample_surface(m, 1, 11);
  EXPECT_EQ(s.face_ids[0], u < 0.5 ? 0 : 1);
}

TEST(SampleSurface, PointsLieOnTheirFacesWithTheirNormals) {
  const TriangleMesh m = icosphere(0.1f, 2);
  const Points fn = m.face_normals();
  const SurfaceSamples s = sample_surface(m, 5000, 1);
  for (int i = 0; i < s.points.rows(); ++i) {
    const int f = s.face_ids[i];
    ASSERT_GE(f, 0);
    ASSERT_LT(f, m.num_faces());
    const Vec3d p = s.points.row(i).transpose().cast<double>();
    const TrianglePoint tp =
        closest_point_on_triangle(p, m.vertices.row(m.faces(f, 0)).transpose().cast<double>(),
                                  m.vertices.row(m.faces(f, 1)).transpose().cast<double>(),
                                  m.vertices.row(m.faces(f, 2)).transpose().cast<double>());
    EXPECT_LT((tp.point - p).norm(), 1e-7);
    EXPECT_EQ(s.normals.row(i), fn.row(f));
  }
}

TEST(SampleSurface, ZeroAreaFacesAreNeverChosen) {
  Points v(4, 3);
  v << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0;
  Faces f(3, 3);
  f << 0, 1, 3, 0, 1, 2, 1, 1, 3;  // faces 0 and 2 are degenerate
  const SurfaceSamples s = sample_surface({v, f}, 1000, 5);
  EXPECT_TRUE((s.face_ids.array() == 1).all());
}

TEST(SampleSurface, EmptyAndErrors) {
  EXPECT_EQ(sample_surface(icosphere(1.0f, 0), 0, 1).points.rows(), 0);
  EXPECT_THROW(sample_surface(TriangleMesh(), 10, 1), Error);
  EXPECT_THROW(sample_surface(icosphere(1.0f, 0), -1, 1), Error);
}
