/// @file
/// @brief TriangleMesh: areas, normals, bounds, edge topology, volume, rigid transform.
#include "gears/geometry/triangle_mesh.hpp"

#include <gtest/gtest.h>

#include "gears/core/error.hpp"
#include "gears/geometry/primitives.hpp"

using namespace gears;

namespace {
/// A single right triangle in the z = 0 plane with legs 2 (x) and 3 (y), CCW from +z.
TriangleMesh right_triangle() {
  Points v(3, 3);
  v << 0, 0, 0, 2, 0, 0, 0, 3, 0;
  Faces f(1, 3);
  f << 0, 1, 2;
  return {v, f};
}
}  // namespace

TEST(TriangleMesh, AreaAndNormalOfOneTriangle) {
  const TriangleMesh m = right_triangle();
  EXPECT_FLOAT_EQ(m.face_areas()[0], 3.0f);
  EXPECT_DOUBLE_EQ(m.total_area(), 3.0);
  EXPECT_NEAR((m.face_normals().row(0) - Eigen::RowVector3f(0, 0, 1)).norm(), 0, 1e-7);
  EXPECT_EQ(m.open_edge_count(), 3);
  EXPECT_FALSE(m.is_watertight());
  EXPECT_NEAR((m.extent() - Vec3(2, 3, 0)).norm(), 0, 1e-7);
}

TEST(TriangleMesh, BoxAreaVolumeAndTopology) {
  const TriangleMesh m = box(Vec3(1, 2, 3));
  EXPECT_NEAR(m.total_area(), 2 * (1 * 2 + 2 * 3 + 1 * 3), 1e-9);
  EXPECT_NEAR(m.volume(), 6.0, 1e-9);
  EXPECT_TRUE(m.is_watertight());
  EXPECT_EQ(m.open_edge_count(), 0);
  EXPECT_EQ(m.non_manifold_edge_count(), 0);
  EXPECT_EQ(m.inconsistent_edge_count(), 0);
  const Eigen::AlignedBox3f bb = m.bounding_box();
  EXPECT_NEAR((bb.min() - Vec3(-0.5f, -1, -1.5f)).norm(), 0, 1e-7);
  EXPECT_NEAR((bb.max() - Vec3(0.5f, 1, 1.5f)).norm(), 0, 1e-7);
}

TEST(TriangleMesh, VolumeIsSignedByOrientation) {
  TriangleMesh m = box(Vec3(1, 1, 1));
  m.faces.col(1).swap(m.faces.col(2));  // every face flipped
  EXPECT_NEAR(m.volume(), -1.0, 1e-9);
  EXPECT_EQ(m.inconsistent_edge_count(), 0);         // consistently inward still
  m.faces.row(0) = m.faces.row(0).reverse().eval();  // flip one back: its 3 edges now disagree
  EXPECT_EQ(m.inconsistent_edge_count(), 3);
}

TEST(TriangleMesh, RemovingAFaceOpensThreeEdges) {
  TriangleMesh m = icosphere(1.0f, 2);
  Faces f = m.faces.bottomRows(m.num_faces() - 1);
  m.faces = f;
  EXPECT_EQ(m.open_edge_count(), 3);
  EXPECT_FALSE(m.is_watertight());
}

TEST(TriangleMesh, DuplicatedFaceMakesNonManifoldEdges) {
  TriangleMesh m = box(Vec3(1, 1, 1));
  Faces f(m.num_faces() + 1, 3);
  f << m.faces, m.faces.row(0);
  m.faces = f;
  EXPECT_EQ(m.non_manifold_edge_count(), 3);
  EXPECT_FALSE(m.is_watertight());
}

TEST(TriangleMesh, VertexNormalsOfSpherePointOutward) {
  const TriangleMesh m = icosphere(2.0f, 3);
  const Points n = m.vertex_normals();
  for (int v = 0; v < m.num_vertices(); ++v) {
    EXPECT_NEAR(n.row(v).norm(), 1.0f, 1e-5);
    EXPECT_GT(n.row(v).dot(m.vertices.row(v).normalized()), 0.995f);
  }
}

TEST(TriangleMesh, VertexNormalIsAreaWeighted) {
  // Two faces sharing vertex 0: a big one in z=0 (normal +z, area 50) and a small one in x=0
  // (normal +x, area 0.5). The area-weighted normal leans 100:1 towards +z.
  Points v(5, 3);
  v << 0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 1, 0, 0, 0, 1;
  Faces f(2, 3);
  f << 0, 1, 2, 0, 3, 4;
  const Points n = TriangleMesh(v, f).vertex_normals();
  EXPECT_NEAR(n(0, 2) / n(0, 0), 100.0f, 1e-3);
}

TEST(TriangleMesh, TransformedMovesVerticesAndKeepsVolume) {
  const TriangleMesh m = box(Vec3(1, 2, 3));
  const RigidTransform T = RigidTransform::from_axis_angle(Vec3d(0.3, -0.2, 0.9), Vec3d(1, 2, 3));
  const TriangleMesh t = m.transformed(T);
  EXPECT_NEAR(t.volume(), m.volume(), 1e-5);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Vec3d expect = T.apply(Vec3d(m.vertices.row(v).transpose().cast<double>()));
    EXPECT_NEAR((t.vertices.row(v).transpose().cast<double>() - expect).norm(), 0, 1e-6);
  }
}

TEST(TriangleMesh, ValidateRejectsOutOfRangeFaces) {
  TriangleMesh m = right_triangle();
  m.faces(0, 2) = 7;
  EXPECT_THROW(m.validate(), Error);
}

TEST(TriangleMesh, EmptyMesh) {
  const TriangleMesh m;
  EXPECT_TRUE(m.empty());
  EXPECT_FALSE(m.is_watertight());
  EXPECT_EQ(m.total_area(), 0.0);
  EXPECT_EQ(m.extent(), Vec3::Zero());
}
