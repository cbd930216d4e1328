/// @file
/// @brief Primitive generators: counts, closedness, outward orientation, known area and volume.
#include "gears/geometry/primitives.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "gears/core/error.hpp"

using namespace gears;

namespace {
constexpr double kPi = 3.14159265358979323846;

/// Every face normal points away from the centroid of the (convex) mesh.
void expect_outward(const TriangleMesh& m) {
  const Points n = m.face_normals();
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec3 c = (m.vertices.row(m.faces(f, 0)) + m.vertices.row(m.faces(f, 1)) +
                    m.vertices.row(m.faces(f, 2))) /
                   3.0f;
    EXPECT_GT(n.row(f).dot(c.transpose()), 0) << "face " << f;
  }
}
}  // namespace

TEST(Primitives, IcosphereCountsRadiusAndVolume) {
  for (int s = 0; s <= 4; ++s) {
    const TriangleMesh m = icosphere(0.5f, s);
    EXPECT_EQ(m.num_vertices(), 10 * (1 << (2 * s)) + 2);
    EXPECT_EQ(m.num_faces(), 20 * (1 << (2 * s)));
    EXPECT_TRUE(m.is_watertight());
    EXPECT_EQ(m.inconsistent_edge_count(), 0);
    for (int v = 0; v < m.num_vertices(); ++v) EXPECT_NEAR(m.vertices.row(v).norm(), 0.5f, 1e-6);
    expect_outward(m);
  }
  // An inscribed polyhedron: volume below the sphere's, converging to it.
  const double sphere = 4.0 / 3.0 * kPi * 0.125;
  const double v4 = icosphere(0.5f, 4).volume();
  EXPECT_LT(v4, sphere);
  EXPECT_GT(v4, 0.99 * sphere);
}

TEST(Primitives, BoxIsClosedAndOutward) {
  const TriangleMesh m = box(Vec3(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(m.num_vertices(), 8);
  EXPECT_EQ(m.num_faces(), 12);
  EXPECT_TRUE(m.is_watertight());
  expect_outward(m);
  EXPECT_NEAR(m.volume(), 0.006, 1e-9);
}

TEST(Primitives, CylinderAreaAndVolume) {
  const int n = 64;
  const TriangleMesh m = cylinder(0.5f, 2.0f, n);
  EXPECT_EQ(m.num_vertices(), 2 * n + 2);
  EXPECT_EQ(m.num_faces(), 4 * n);
  EXPECT_TRUE(m.is_watertight());
  EXPECT_EQ(m.inconsistent_edge_count(), 0);
  expect_outward(m);
  // Inscribed regular n-gon prism: exact closed forms.
  const double polygon = 0.5 * n * 0.25 * std::sin(2 * kPi / n);
  EXPECT_NEAR(m.volume(), polygon * 2.0, 1e-6);
  const double side = n * 2 * 0.5 * std::sin(kPi / n) * 2.0;
  EXPECT_NEAR(m.total_area(), 2 * polygon + side, 1e-5);
}

TEST(Primitives, RejectBadArguments) {
  EXPECT_THROW(icosphere(-1.0f, 2), Error);
  EXPECT_THROW(box(Vec3(1, 0, 1)), Error);
  EXPECT_THROW(cylinder(1.0f, 1.0f, 2), Error);
}
