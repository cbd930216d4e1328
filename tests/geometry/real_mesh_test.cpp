/// @file
/// @brief Geometry on a real scanned mesh (YCB 025_mug): topology, inside test, SDF, volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "gears/core/error.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/sample_surface.hpp"
#include "gears/geometry/sdf_grid.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/geometry/voxelize.hpp"
#include "io/io_test_util.hpp"

using namespace gears;

namespace {

/// The mug, or an empty mesh (and the test skips) when the shared data is absent.
const TriangleMesh& mug() {
  static const TriangleMesh mesh = [] {
    const std::string path = test::ycb_mesh("025_mug");
    return path.empty() ? TriangleMesh() : TriangleMesh::load(path);
  }();
  return mesh;
}

#define REQUIRE_MUG() \
  if (mug().empty()) GTEST_SKIP() << "YCB data not found under " << test::shared_dir()

}  // namespace

TEST(RealMesh, MugTopologyAndSize) {
  REQUIRE_MUG();
  const TriangleMesh& m = mug();
  std::cout << "mug: " << m.num_vertices() << " vertices, " << m.num_faces() << " faces, "
            << m.open_edge_count() << " open edges, " << m.non_manifold_edge_count()
            << " non-manifold edges, " << m.inconsistent_edge_count()
            << " inconsistent edges, extent " << m.extent().transpose() << " m, volume "
            << m.volume() * 1e6 << " cm3, area " << m.total_area() * 1e4 << " cm2\n";
  EXPECT_GT(m.extent().maxCoeff(), 0.08f);  // a mug is about 12 cm across with the handle
  EXPECT_LT(m.extent().maxCoeff(), 0.2f);
  EXPECT_GT(m.volume(), 0);  // outward-oriented overall
}

TEST(RealMesh, MugInsideTest) {
  REQUIRE_MUG();
  const TriangleMesh& m = mug();
  const MeshQuery q(m);
  const SurfaceSamples s = sample_surface(m, 2000, 1);
  // The mug's wall is only 2–3 mm thick in places, so a 2 mm push can come out on the other
  // side. Check a 0.5 mm push everywhere, and a 2 mm push where the point is still 2 mm from
  // every surface (the wall is thicker than 4 mm there).
  for (const float push : {0.0005f, 0.002f}) {
    const Points in = s.points - push * s.normals;
    const Points out = s.points + push * s.normals;
    const auto inside_in = q.is_inside_batch(in);
    const auto inside_out = q.is_inside_batch(out);
    const Eigen::VectorXf depth = q.unsigned_distance_batch(in);
    int deep = 0, deep_inside = 0;
    for (int i = 0; i < in.rows(); ++i) {
      if (depth[i] < 0.95f * push) continue;
      ++deep;
      deep_inside += inside_in[i];
    }
    const double frac_in = inside_in.cast<double>().mean();
    const double frac_out = inside_out.cast<double>().mean();
    const double frac_deep = static_cast<double>(deep_inside) / std::max(deep, 1);
    std::cout << "mug: push " << push * 1e3 << " mm: " << 100 * frac_in << " % of -normal points"
              << " inside (" << 100 * frac_deep << " % of the " << deep << " still that deep), "
              << 100 * frac_out << " % of +normal points inside\n";
    EXPECT_GT(deep, 500);
    EXPECT_GT(frac_deep, 0.97);
    EXPECT_LT(frac_out, 0.03);
    if (push < 0.001f) {
      EXPECT_GT(frac_in, 0.95);
    }
  }

  // Far outside the bounding box, everything is outside.
  const Eigen::AlignedBox3f bb = m.bounding_box();
  for (int a = 0; a < 3; ++a) {
    for (const float side : {-1.0f, 1.0f}) {
      Vec3 p = bb.center();
      p[a] += side * (bb.sizes()[a] / 2 + 0.05f);
      EXPECT_FALSE(q.is_inside(p)) << p.transpose();
    }
  }
}

TEST(RealMesh, MugVoxelVolumeAndSdf) {
  REQUIRE_MUG();
  const TriangleMesh& m = mug();
  const MeshQuery q(m);
  const double vox = voxelize(q, 0.001).volume();
  std::cout << "mug: voxel volume (1 mm) " << vox * 1e6 << " cm3 vs divergence " << m.volume() * 1e6
            << " cm3\n";
  EXPECT_NEAR(vox / m.volume(), 1.0, 0.05);
  const SdfGrid g = SdfGrid::build(q, 0.003f, 0.01f);
  const SurfaceSamples s = sample_surface(m, 500, 2);
  int agree = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 p = s.points.row(i).transpose() + 0.01f * s.normals.row(i).transpose();
    agree += std::abs(g.value(p) - q.signed_distance(p)) < 0.0015f;
  }
  EXPECT_GT(agree, 450);
}

TEST(RealMesh, LoadReportsAMissingFile) {
  EXPECT_THROW(TriangleMesh::load(test::shared_dir() + "/data/ycb/no_such_object/textured.obj"),
               Error);
}
