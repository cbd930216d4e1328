/// @file
/// @brief Procedural objects are closed, outward-oriented and of the requested size.
#include "gears/data/object_mesh.hpp"

#include <gtest/gtest.h>

using namespace gears;

TEST(ObjectMesh, SphereMeshIsClosedWithTheRightVolume) {
  const TriangleMesh m = mesh_implicit(sdf_sphere(0.05), 0.002);
  EXPECT_TRUE(m.is_watertight());
  const double exact = 4.0 / 3.0 * M_PI * 0.05 * 0.05 * 0.05;
  EXPECT_NEAR(m.volume(), exact, 0.01 * exact);  // positive: faces point outwards
}

TEST(ObjectMesh, EveryKindIsClosedAndOfTheRequestedSize) {
  for (ObjectKind kind : all_object_kinds()) {
    for (double size : {0.02, 0.3}) {
      const ProceduralObject obj = make_procedural_object(kind, size, 11, 48);
      const std::string what = obj.name + " at " + std::to_string(size);
      EXPECT_TRUE(obj.mesh.is_watertight()) << what;
      EXPECT_GT(obj.mesh.volume(), 0.0) << what;
      // Marching cubes cuts corners by at most about a sample.
      EXPECT_NEAR(obj.mesh.extent().maxCoeff(), size, 2.5 * size / 48) << what;
      EXPECT_NEAR(obj.mesh.bounding_box().min().z(), 0.0, 1.5 * size / 48) << what;
    }
  }
}

TEST(ObjectMesh, SameSeedSameMesh) {
  const ProceduralObject a = make_procedural_object(ObjectKind::kMug, 0.1, 3, 40);
  const ProceduralObject b = make_procedural_object(ObjectKind::kMug, 0.1, 3, 40);
  const ProceduralObject c = make_procedural_object(ObjectKind::kMug, 0.1, 4, 40);
  EXPECT_TRUE(a.mesh.vertices == b.mesh.vertices);
  EXPECT_TRUE(a.mesh.faces == b.mesh.faces);
  EXPECT_FALSE(a.mesh.vertices.rows() == c.mesh.vertices.rows() &&
               a.mesh.vertices == c.mesh.vertices);
}
