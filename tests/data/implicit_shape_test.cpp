/// @file
/// @brief Signed-distance primitives: exact values where known, signs, composition, sizing.
#include "gears/data/implicit_shape.hpp"

#include <gtest/gtest.h>

#include <random>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/procedural_objects.hpp"

using namespace gears;

TEST(ImplicitShape, ExactDistancesOfPrimitives) {
  EXPECT_NEAR(sdf_sphere(0.5).sdf(Vec3d(1, 0, 0)), 0.5, 1e-12);
  EXPECT_NEAR(sdf_sphere(0.5).sdf(Vec3d(0, 0, 0)), -0.5, 1e-12);
  const ImplicitShape box = sdf_box(Vec3d(1, 2, 3));
  EXPECT_NEAR(box.sdf(Vec3d(2, 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(box.sdf(Vec3d(2, 3, 0)), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(box.sdf(Vec3d(0.5, 0, 0)), -0.5, 1e-12);
  EXPECT_NEAR(sdf_cylinder(1, 2).sdf(Vec3d(0, 3, 0)), 2.0, 1e-12);
  EXPECT_NEAR(sdf_cylinder(1, 2).sdf(Vec3d(0, 0, 2.5)), 0.5, 1e-12);
  EXPECT_NEAR(sdf_capsule(0.5, 1).sdf(Vec3d(0, 0, 2)), 0.5, 1e-12);
  EXPECT_NEAR(sdf_torus(1, 0.25).sdf(Vec3d(1, 0, 0)), -0.25, 1e-12);
  EXPECT_NEAR(sdf_torus(1, 0.25).sdf(Vec3d(0, 0, 0)), 0.75, 1e-12);
}

TEST(ImplicitShape, RevolvedRectangleIsACylinder) {
  const ImplicitShape rev = sdf_revolved({{-1.0, 0.5}, {1.0, 0.5}});
  const ImplicitShape cyl = sdf_cylinder(0.5, 1.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 500; ++i) {
    const Vec3d p(u(rng), u(rng), u(rng));
    EXPECT_NEAR(rev.sdf(p), cyl.sdf(p), 1e-9) << p.transpose();
  }
}

TEST(ImplicitShape, SphereSuperquadricAndEllipsoidAgreeOnTheSurface) {
  const ImplicitShape sq = sdf_superquadric(Vec3d(1, 1, 1), 1.0, 1.0);
  const ImplicitShape el = sdf_ellipsoid(Vec3d(1, 1, 1));
  for (const Vec3d& p : {Vec3d(2, 0, 0), Vec3d(0.3, 0.2, 0.1), Vec3d(0, 0, -1)}) {
    EXPECT_NEAR(sq.sdf(p), p.norm() - 1, 1e-9);
    EXPECT_NEAR(el.sdf(p), p.norm() - 1, 1e-9);
  }
}

TEST(ImplicitShape, CompositionAndTransform) {
  const ImplicitShape a = sdf_sphere(1),
                      b = sdf_transform(sdf_sphere(1), Mat3d::Identity(), Vec3d(1.5, 0, 0));
  const ImplicitShape u = sdf_union(a, b), s = sdf_subtract(a, b);
  EXPECT_NEAR(u.sdf(Vec3d(2.5, 0, 0)), 0.0, 1e-12);
  EXPECT_LT(u.sdf(Vec3d(0.75, 0, 0)), 0.0);
  EXPECT_GT(s.sdf(Vec3d(0.75, 0, 0)), 0.0);  // carved out
  EXPECT_LT(s.sdf(Vec3d(-0.5, 0, 0)), 0.0);
  // A smooth union is never larger than the plain union.
  const ImplicitShape k = sdf_union(a, b, 0.2);
  for (double x = -1; x < 3; x += 0.1)
    EXPECT_LE(k.sdf(Vec3d(x, 0.3, 0)), u.sdf(Vec3d(x, 0.3, 0)) + 1e-12);
  const ImplicitShape r = sdf_transform(
      sdf_box(Vec3d(1, 0.1, 0.1)), axis_angle_to_matrix(Vec3d(0, 0, M_PI / 2)), Vec3d(0, 0, 5));
  EXPECT_LT(r.sdf(Vec3d(0, 0.9, 5)), 0.0);
  EXPECT_GT(r.sdf(Vec3d(0.9, 0, 5)), 0.0);
  EXPECT_NEAR(r.box_max.y(), 1.0, 1e-9);
}

TEST(ProceduralObjects, ShapesHaveRequestedSizeAndRestOnTheGround) {
  for (ObjectKind kind : all_object_kinds()) {
    for (double size : {0.03, 0.12, 0.3}) {
      const ImplicitShape s = make_object_shape(kind, size, 7);
      EXPECT_NEAR((s.box_max - s.box_min).maxCoeff(), size, 1e-9) << object_kind_name(kind);
      EXPECT_NEAR(s.box_min.z(), 0.0, 1e-9);
      EXPECT_EQ(parse_object_kind(object_kind_name(kind)), kind);
    }
  }
  EXPECT_THROW(parse_object_kind("teapot"), Error);
}
