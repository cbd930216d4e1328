/// @file
/// @brief Voxelisation: cube and sphere volumes, overlapping boxes, lattice alignment, holes.
#include "gears/geometry/voxelize.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "gears/core/error.hpp"
#include "gears/geometry/primitives.hpp"

using namespace gears;

namespace {
constexpr double kPi = 3.14159265358979323846;

TriangleMesh translated(const TriangleMesh& m, const Vec3d& t) {
  RigidTransform T;
  T.t = t;
  return m.transformed(T);
}
}  // namespace

TEST(Voxelize, UnitCubeVolume) {
  const VoxelGrid g = voxelize(box(Vec3(1, 1, 1)), 0.05);
  EXPECT_EQ(g.dims, Eigen::Vector3i::Constant(20));
  EXPECT_NEAR(g.volume(), 1.0, 0.02);
  // A rotated cube is not grid-aligned: the boundary voxels now matter, still within 2 %.
  const TriangleMesh rot =
      box(Vec3(1, 1, 1))
          .transformed(RigidTransform::from_axis_angle(Vec3d(0.3, 0.5, 0.2), Vec3d(0.1, 0.2, 0.3)));
  EXPECT_NEAR(voxelize(rot, 0.02).volume(), 1.0, 0.02);
}

TEST(Voxelize, SphereVolume) {
  const double r = 0.05;
  const VoxelGrid g = voxelize(icosphere(static_cast<float>(r), 4), 0.002);
  const double exact = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(g.volume() / exact, 1.0, 0.03);
  EXPECT_FALSE(g.occupied(0, 0, 0));  // a corner of the bounding box is outside the sphere
  EXPECT_TRUE(g.occupied(g.dims.x() / 2, g.dims.y() / 2, g.dims.z() / 2));
}

TEST(Voxelize, HoledSphereStillFills) {
  TriangleMesh m = icosphere(0.05f, 3);
  Faces f = m.faces.bottomRows(m.num_faces() - 1);
  m.faces = f;
  const double exact = icosphere(0.05f, 3).volume();
  EXPECT_NEAR(voxelize(m, 0.002).volume() / exact, 1.0, 0.03);
}

TEST(Voxelize, OverlappingBoxes) {
  // a spans [-5, 5] cm on every axis; c (6 cm cube centred at (6, 0, 5) cm) spans x [3, 9],
  // y [-3, 3], z [2, 8]: the overlap is 2 × 6 × 3 cm.
  const TriangleMesh a = box(Vec3(0.1f, 0.1f, 0.1f));
  const TriangleMesh c = translated(box(Vec3(0.06f, 0.06f, 0.06f)), Vec3d(0.06, 0.0, 0.05));
  const double overlap = 0.02 * 0.06 * 0.03;
  EXPECT_NEAR(intersection_volume(a, c, 0.002), overlap, 0.03 * overlap);
  EXPECT_NEAR(intersection_volume(c, a, 0.002), overlap, 0.03 * overlap);
  // Moved up to z [5, 11] the boxes only touch.
  const TriangleMesh b = translated(box(Vec3(0.06f, 0.06f, 0.06f)), Vec3d(0.06, 0.0, 0.08));
  EXPECT_NEAR(intersection_volume(a, b, 0.002), 0.0, 1e-9);
  const TriangleMesh far = translated(a, Vec3d(1, 0, 0));
  EXPECT_EQ(intersection_volume(a, far, 0.002), 0.0);
  // A solid intersected with itself gives its own volume.
  EXPECT_NEAR(intersection_volume(a, a, 0.005), 0.001, 0.02 * 0.001);
}

TEST(Voxelize, CommonLatticeAlignsGrids) {
  const TriangleMesh a = box(Vec3(0.1f, 0.1f, 0.1f));
  const TriangleMesh b = translated(icosphere(0.03f, 3), Vec3d(0.04, 0.01, -0.02));
  const Vec3d lattice(0.0013, -0.0007, 0.0021);
  const VoxelGrid ga = voxelize(a, 0.003, lattice), gb = voxelize(b, 0.003, lattice);
  for (const VoxelGrid* g : {&ga, &gb}) {
    const Eigen::Array3d cells = (g->origin - lattice).array() / 0.003;
    EXPECT_LT((cells - cells.round()).abs().maxCoeff(), 1e-6);
  }
  // Brute-force the overlap voxel by voxel through the centres' world positions.
  long both = 0;
  for (int k = 0; k < gb.dims.z(); ++k)
    for (int j = 0; j < gb.dims.y(); ++j)
      for (int i = 0; i < gb.dims.x(); ++i) {
        if (!gb.occupied(i, j, k)) continue;
        const Vec3d c = gb.centre(i, j, k);
        const Eigen::Array3d ia = ((c - ga.origin) / 0.003).array().floor();
        if ((ia < 0).any() || (ia >= ga.dims.cast<double>().array()).any()) continue;
        both += ga.occupied(static_cast<int>(ia.x()), static_cast<int>(ia.y()),
                            static_cast<int>(ia.z()));
      }
  EXPECT_NEAR(intersection_volume(ga, gb), both * 0.003 * 0.003 * 0.003, 1e-12);
  EXPECT_GT(both, 0);
  // Grids on different lattices or pitches are refused.
  EXPECT_THROW(intersection_volume(ga, voxelize(b, 0.003, Vec3d(0.001, 0, 0))), Error);
  EXPECT_THROW(intersection_volume(ga, voxelize(b, 0.004, lattice)), Error);
}

TEST(Voxelize, Errors) {
  EXPECT_THROW(voxelize(box(Vec3(1, 1, 1)), 0.0), Error);
  EXPECT_THROW(voxelize(box(Vec3(1, 1, 1)), 1e-5), Error);  // 10^15 voxels
  EXPECT_EQ(voxelize(TriangleMesh(), 0.1).count(), 0);
}
