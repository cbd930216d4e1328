/// @file
/// @brief MeshQuery: closest point against brute force, inside test on a holed sphere, rays.
#include "gears/geometry/mesh_query.hpp"
#include "geometry/geometry_test_util.hpp"

#include <gtest/gtest.h>

#include <random>

#include "gears/geometry/closest_point_triangle.hpp"
#include "gears/geometry/primitives.hpp"

using namespace gears;

namespace {

/// Minimum over every face: the reference for closest_point.
double brute_distance(const TriangleMesh& m, const Vec3& p) {
  double best = 1e300;
  for (int f = 0; f < m.num_faces(); ++f) {
    const TrianglePoint tp = closest_point_on_triangle(
        p.cast<double>(), m.vertices.row(m.faces(f, 0)).transpose().cast<double>(),
        m.vertices.row(m.faces(f, 1)).transpose().cast<double>(),
        m.vertices.row(m.faces(f, 2)).transpose().cast<double>());
    best = std::min(best, (tp.point - p.cast<double>()).norm());
  }
  return best;
}

/// An icosphere with face `removed` deleted: a mesh with one small hole.
TriangleMesh holed_sphere(float r, int subdivisions, int removed) {
  TriangleMesh m = icosphere(r, subdivisions);
  Faces f(m.num_faces() - 1, 3);
  f << m.faces.topRows(removed), m.faces.bottomRows(m.num_faces() - removed - 1);
  m.faces = f;
  return m;
}

}  // namespace

TEST(MeshQuery, ClosestPointMatchesBruteForce) {
  const TriangleMesh m = icosphere(0.05f, 2).transformed(
      RigidTransform::from_axis_angle(Vec3d(0.1, 0.2, 0.3), Vec3d(0.01, -0.02, 0.03)));
  const MeshQuery q(m);
  std::mt19937 rng(2);
  const Points pts = test::random_points(500, rng, 0.1f);
  const ClosestPoints batch = q.closest_point_batch(pts);
  for (int i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const ClosestPoint c = q.closest_point(p);
    EXPECT_NEAR(c.distance, brute_distance(m, p), 1e-7);
    EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-7);
    ASSERT_GE(c.face, 0);
    // The point is the barycentric combination of its face's corners.
    Vec3 combo = Vec3::Zero();
    for (int k = 0; k < 3; ++k)
      combo += c.barycentric[k] * m.vertices.row(m.faces(c.face, k)).transpose();
    EXPECT_NEAR((combo - c.point).norm(), 0, 1e-7);
    EXPECT_EQ(batch.faces[i], c.face);
    EXPECT_EQ(batch.distances[i], c.distance);
    EXPECT_EQ(batch.points.row(i), c.point.transpose());
  }
}

TEST(MeshQuery, ABoundOnTheDistanceGivesTheSameClosestPoint) {
  // A bound at or above the distance prunes the search and changes nothing; one below it (a
  // caller's mistake) falls back to the whole mesh.
  const TriangleMesh m = icosphere(0.05f, 3);
  const MeshQuery q(m);
  std::mt19937 rng(5);
  const Points pts = test::random_points(300, rng, 0.12f);
  for (int i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const ClosestPoint exact = q.closest_point(p);
    for (float bound : {exact.distance, exact.distance + 0.004f, 0.5f * exact.distance}) {
      const ClosestPoint c = q.closest_point(p, bound);
      EXPECT_EQ(c.face, exact.face);
      EXPECT_EQ(c.distance, exact.distance);
      EXPECT_EQ(c.point, exact.point);
    }
  }
}

TEST(MeshQuery, InsideOfClosedBoxAndSphere) {
  const MeshQuery qb(box(Vec3(0.1f, 0.2f, 0.3f)));
  EXPECT_TRUE(qb.is_inside(Vec3(0, 0, 0)));
  EXPECT_TRUE(qb.is_inside(Vec3(0.049f, 0.099f, 0.149f)));
  EXPECT_FALSE(qb.is_inside(Vec3(0.051f, 0, 0)));
  EXPECT_FALSE(qb.is_inside(Vec3(1, 1, 1)));
  EXPECT_NEAR(qb.signed_distance(Vec3(0, 0, 0)), -0.05f, 1e-7);
  EXPECT_NEAR(qb.signed_distance(Vec3(0.08f, 0, 0)), 0.03f, 1e-7);
}

TEST(MeshQuery, InsideTestSurvivesASmallHole) {
  const float r = 0.05f;
  const int removed = 17;
  const TriangleMesh m = holed_sphere(r, 3, removed);
  ASSERT_EQ(m.open_edge_count(), 3);
  const MeshQuery q(m);
  std::mt19937 rng(4);
  const Points pts = test::random_points(4000, rng, 1.5f * r);
  const auto inside = q.is_inside_batch(pts);
  int checked = 0, wrong = 0;
  for (int i = 0; i < pts.rows(); ++i) {
    const float d = pts.row(i).norm();
    if (std::abs(d - r) < 0.02f * r) continue;  // the polyhedron sits up to 0.3 % inside r
    ++checked;
    if (inside[i] != (d < r)) ++wrong;
    EXPECT_EQ(q.is_inside(Vec3(pts.row(i).transpose())), inside[i]);
  }
  EXPECT_GT(checked, 3500);
  EXPECT_EQ(wrong, 0) << wrong << " of " << checked << " points misclassified";
  // Single-ray parity would fail for the rays that leave through the hole; check the point
  // right under the hole, where at least one of the rays does.
  const Vec3 hole = (m.vertices.row(icosphere(r, 3).faces(removed, 0)) +
                     m.vertices.row(icosphere(r, 3).faces(removed, 1)) +
                     m.vertices.row(icosphere(r, 3).faces(removed, 2)))
                        .transpose() /
                    3.0f;
  EXPECT_TRUE(q.is_inside(Vec3(0.5f * hole)));
  EXPECT_TRUE(q.ray_hits(Vec3(0.5f * hole), hole.normalized()).empty());  // straight out
}

TEST(MeshQuery, RayHitsCountCrossingsOnceAtEdgesAndVertices) {
  const TriangleMesh m = box(Vec3(1, 1, 1));
  const MeshQuery q(m);
  // Through the centre along +z: the top face's diagonal edge passes (0,0,0.5), so Embree
  // reports both triangles there; they must merge into one crossing each side.
  const auto hits = q.ray_hits(Vec3(0, 0, -2), Vec3(0, 0, 1));
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits[0].t, 1.5f, 1e-6);
  EXPECT_TRUE(hits[0].front_facing);
  EXPECT_NEAR(hits[1].t, 2.5f, 1e-6);
  EXPECT_FALSE(hits[1].front_facing);
  // Through two opposite corners: each is a vertex shared by several faces.
  const auto diag = q.ray_hits(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  EXPECT_EQ(diag.size(), 2u);
  EXPECT_TRUE(q.ray_hits(Vec3(0, 0, 0), Vec3(1, 0, 0), 0.4f).empty());  // t_max stops short
}

TEST(MeshQuery, SignedDistanceOnSphere) {
  const float r = 0.05f;
  const MeshQuery q(icosphere(r, 4));
  std::mt19937 rng(8);
  const Points pts = test::random_points(300, rng, 0.1f);
  const Eigen::VectorXf sd = q.signed_distance_batch(pts);
  for (int i = 0; i < pts.rows(); ++i) {
    EXPECT_NEAR(sd[i], pts.row(i).norm() - r, 3e-4f);  // polyhedral vs true sphere
  }
}

TEST(MeshQuery, EmptyMesh) {
  const MeshQuery q{TriangleMesh()};
  const ClosestPoint c = q.closest_point(Vec3(0, 0, 0));
  EXPECT_EQ(c.face, -1);
  EXPECT_TRUE(std::isinf(c.distance));
  EXPECT_FALSE(q.is_inside(Vec3(0, 0, 0)));
  EXPECT_TRUE(q.ray_hits(Vec3(0, 0, 0), Vec3(1, 0, 0)).empty());
}
