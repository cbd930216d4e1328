/// @file
/// @brief Signed-distance functions of procedural primitives and their smooth composition,
/// the source of gears' procedural training objects (meshed by marching cubes).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "gears/core/types.hpp"

namespace gears {

/// A solid given by a signed-distance-like function (negative inside, metres) and a box that
/// contains it. Composite shapes are bounds on the true distance, which is all meshing needs.
struct ImplicitShape {
  std::function<double(const Vec3d&)> sdf;
  Vec3d box_min = Vec3d::Zero();
  Vec3d box_max = Vec3d::Zero();
};

// Primitives, centred at the origin, axis of symmetry along +z.
ImplicitShape sdf_sphere(double radius);
ImplicitShape sdf_ellipsoid(const Vec3d& radii);
/// Box with half extents `half` and edges rounded by `rounding` (≤ min half extent).
ImplicitShape sdf_box(const Vec3d& half, double rounding = 0.0);
ImplicitShape sdf_cylinder(double radius, double half_height, double rounding = 0.0);
/// Segment from (0,0,−half_length) to (0,0,half_length) swept by a sphere of `radius`.
ImplicitShape sdf_capsule(double radius, double half_length);
/// Torus in the xy plane: ring radius `major`, tube radius `minor`.
ImplicitShape sdf_torus(double major, double minor);
/// Capped cone from radius r_bottom at z = −half_height to r_top at z = +half_height.
ImplicitShape sdf_cone(double r_bottom, double r_top, double half_height);
/// Superquadric |x/a|^(2/e2)... with exponents e1 (vertical) and e2 (horizontal), radii `radii`.
ImplicitShape sdf_superquadric(const Vec3d& radii, double e1, double e2);
/// Solid of revolution about z of a closed profile r(z) given at increasing heights (z, r),
/// r ≥ 0; flat caps at the first and last height.
ImplicitShape sdf_revolved(const std::vector<Eigen::Vector2d>& profile);

// Composition.
/// Smooth union (polynomial smooth minimum with blend radius k; k = 0 is the plain union).
ImplicitShape sdf_union(const ImplicitShape& a, const ImplicitShape& b, double k = 0.0);
/// a with b carved out.
ImplicitShape sdf_subtract(const ImplicitShape& a, const ImplicitShape& b);
/// The shape moved rigidly: x ↦ R x + t.
ImplicitShape sdf_transform(const ImplicitShape& s, const Mat3d& R, const Vec3d& t);

}  // namespace gears
