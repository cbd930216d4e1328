/// @file
/// @brief The closest point of a triangle to a query point, with its barycentric coordinates.
#pragma once

#include "gears/core/types.hpp"

namespace gears {

/// The closest point on a triangle and its barycentric weights (w_a, w_b, w_c), each in [0, 1]
/// and summing to 1, so point = w_a a + w_b b + w_c c.
struct TrianglePoint {
  Vec3d point;
  Vec3d barycentric;
};

/// Closest point on triangle (a, b, c) to p, by classifying p into the Voronoi regions of the
/// corners, edges and face. Exact for degenerate (zero-area) triangles too: they fall back to
/// the closest of the three edges.
TrianglePoint closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b,
                                        const Vec3d& c);

}  // namespace gears
