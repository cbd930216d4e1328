/// @file
/// @brief Closed primitive meshes (icosphere, box, cylinder) centred at the origin.
#pragma once

#include "gears/geometry/triangle_mesh.hpp"

namespace gears {

/// A sphere of the given radius made by subdividing an icosahedron `subdivisions` times and
/// projecting onto the sphere: 10·4^s + 2 vertices, 20·4^s faces, closed, outward CCW faces.
TriangleMesh icosphere(float radius, int subdivisions);

/// An axis-aligned box centred at the origin with side lengths `extents` (x, y, z): 8 vertices,
/// 12 faces, closed, outward CCW faces.
TriangleMesh box(const Vec3& extents);

/// A cylinder of radius r and height h along z, centred at the origin, with `segments` sides
/// and capped ends (fan around a centre vertex): 2·segments + 2 vertices, 4·segments faces.
TriangleMesh cylinder(float radius, float height, int segments);

}  // namespace gears
