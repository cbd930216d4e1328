/// @file
/// @brief Meshing of implicit shapes, and the procedural objects of the data engine.
#pragma once

#include <cstdint>
#include <string>

#include "gears/data/procedural_objects.hpp"
#include "gears/geometry/triangle_mesh.hpp"

namespace gears {

/// Triangulates the zero level set of `shape` by marching cubes with samples `pitch` apart
/// over its box padded by two samples; the result is closed and outward-oriented.
TriangleMesh mesh_implicit(const ImplicitShape& shape, double pitch);

/// A generated object: its kind, size, seed and closed mesh (metres, resting on z = 0).
struct ProceduralObject {
  std::string name;  ///< e.g. "mug-0007"
  ObjectKind kind = ObjectKind::kBox;
  double size = 0.1;  ///< largest extent (m)
  uint64_t seed = 0;
  TriangleMesh mesh;
};

/// make_object_shape meshed with `resolution` samples along the largest extent.
ProceduralObject make_procedural_object(ObjectKind kind, double size, uint64_t seed,
                                        int resolution = 96);

}  // namespace gears
