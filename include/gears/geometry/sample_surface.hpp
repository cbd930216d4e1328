/// @file
/// @brief Area-weighted random sampling of points on a mesh surface, with face normals.
#pragma once

#include <cstdint>

#include "gears/geometry/triangle_mesh.hpp"

namespace gears {

/// Points sampled on a surface with the normal and index of the face each lies on.
struct SurfaceSamples {
  /// #N by 3 positions on the surface.
  Points points;
  /// #N by 3 unit normals of the faces the samples lie on.
  Points normals;
  /// #N face index of each sample.
  Eigen::VectorXi face_ids;
};

/// Draws n points uniformly over the surface area (a face is chosen with probability ∝ its
/// area, then a point uniformly inside it), the sampling of the cube and joint-local sensors.
/// Reproducible: the same (mesh, n, seed) gives the same samples on every platform, because
/// the random numbers come from std::mt19937_64 (whose output the standard fixes) mapped to
/// [0, 1) by our own code rather than std::uniform_real_distribution (whose algorithm is
/// implementation-defined). O(F + n log F). Throws gears::Error when n > 0 and the mesh has no
/// area.
SurfaceSamples sample_surface(const TriangleMesh& mesh, int n, uint64_t seed);

}  // namespace gears
