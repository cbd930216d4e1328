/// @file
/// @brief marching_cubes: closed, edge- and vertex-manifold, outward output on known shapes
/// and random fields.
#include "gears/geometry/marching_cubes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <utility>

#include "gears/core/error.hpp"
#include "geometry/geometry_test_util.hpp"

namespace gears {
namespace {

template <typename Field>
ScalarGrid sample(Field field, int n, float lo, float hi) {
  ScalarGrid g;
  g.dims = Eigen::Vector3i(n, n, n);
  g.origin = Vec3::Constant(lo);
  g.spacing = (hi - lo) / static_cast<float>(n - 1);
  g.values.resize(static_cast<size_t>(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 p = g.origin + g.spacing * Vec3(static_cast<float>(i), static_cast<float>(j),
                                                   static_cast<float>(k));
        g.values[i + n * (j + n * k)] = field(p);
      }
  return g;
}

TEST(MarchingCubes, SphereIsClosedOutwardGenusZeroAndAccurate) {
  const float r = 0.7f;
  const ScalarGrid g = sample([&](const Vec3& p) { return p.norm() - r; }, 40, -1.0f, 1.0f);
  Points V;
  Faces F;
  marching_cubes(g, V, F);
  ASSERT_GT(F.rows(), 1000);
  const test::Topology t = test::topology(static_cast<int>(V.rows()), F);
  EXPECT_EQ(t.bad_edges, 0);
  EXPECT_EQ(t.same_direction, 0);
  EXPECT_EQ(t.bad_vertices, 0);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.components, 1);
  for (int v = 0; v < V.rows(); ++v) EXPECT_NEAR(V.row(v).norm(), r, 0.01f) << v;
  const double exact = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(test::signed_volume(V, F), exact, 0.01 * exact);  // positive: normals point out
}

TEST(MarchingCubes, TorusHasEulerZero) {
  const float R = 0.55f, r = 0.2f;
  auto torus = [&](const Vec3& p) {
    const float q = std::sqrt(p.x() * p.x() + p.y() * p.y()) - R;
    return std::sqrt(q * q + p.z() * p.z()) - r;
  };
  Points V;
  Faces F;
  marching_cubes(sample(torus, 48, -1.0f, 1.0f), V, F);
  const test::Topology t = test::topology(static_cast<int>(V.rows()), F);
  EXPECT_EQ(t.bad_edges, 0);
  EXPECT_EQ(t.same_direction, 0);
  EXPECT_EQ(t.bad_vertices, 0);
  EXPECT_EQ(t.euler, 0);
  const double exact = 2.0 * M_PI * M_PI * R * r * r;
  EXPECT_NEAR(test::signed_volume(V, F), exact, 0.02 * exact);
}

TEST(MarchingCubes, RandomFieldsWithAmbiguousCasesStayManifold) {
  // White noise exercises every cube configuration, ambiguous faces included; a positive
  // border keeps the surface closed.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 12;
    ScalarGrid g;
    g.dims = Eigen::Vector3i(n, n, n);
    g.spacing = 0.1f;
    g.values.resize(n * n * n);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const bool border = i == 0 || j == 0 || k == 0 || i == n - 1 || j == n - 1 || k == n - 1;
          g.values[i + n * (j + n * k)] = border ? 1.0f : u(rng);
        }
    Points V;
    Faces F;
    marching_cubes(g, V, F);
    const test::Topology t = test::topology(static_cast<int>(V.rows()), F);
    EXPECT_EQ(t.bad_edges, 0) << trial;
    EXPECT_EQ(t.same_direction, 0) << trial;
    EXPECT_EQ(t.bad_vertices, 0) << trial;
    // Each closed component bounds positive volume, so the total does too.
    EXPECT_GT(test::signed_volume(V, F), 0.0) << trial;
    // Euler characteristic of a closed orientable surface is even, ≤ 2 per component.
    EXPECT_EQ(t.euler % 2, 0) << trial;
    EXPECT_LE(t.euler, 2 * t.components) << trial;
  }
}

TEST(MarchingCubes, InsideOutFieldFlipsOrientation) {
  auto field = [](const Vec3& p) { return p.norm() - 0.5f; };
  Points V1, V2;
  Faces F1, F2;
  marching_cubes(sample(field, 20, -1.0f, 1.0f), V1, F1);
  // iso shifts the level set: radius 0.6 at iso = 0.1.
  marching_cubes(sample(field, 20, -1.0f, 1.0f), V2, F2, 0.1f);
  EXPECT_NEAR(V2.rowwise().norm().mean(), 0.6f, 0.01f);
  EXPECT_GT(test::signed_volume(V2, F2), test::signed_volume(V1, F1));
}

TEST(MarchingCubes, EmptyAndBadGrids) {
  ScalarGrid g;
  g.dims = Eigen::Vector3i(3, 3, 3);
  g.values.assign(27, 1.0f);
  Points V;
  Faces F;
  marching_cubes(g, V, F);
  EXPECT_EQ(V.rows(), 0);
  EXPECT_EQ(F.rows(), 0);
  g.values.resize(26);
  EXPECT_THROW(marching_cubes(g, V, F), Error);
}

}  // namespace
}  // namespace gears
