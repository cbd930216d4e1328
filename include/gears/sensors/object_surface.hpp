/// @file
/// @brief ObjectSurface: dense area-weighted samples of an object's template surface with a
/// KD-tree, made once per object and shared by every frame's sensor reading.
#pragma once

#include <cstdint>

#include "gears/geometry/point_index.hpp"
#include "gears/geometry/triangle_mesh.hpp"

namespace gears {

/// Samples in the object's template frame; a frame's posed object is R_O^t · p + o^t.
class ObjectSurface {
 public:
  /// Draws `num_samples` points with face normals over `mesh` (seeded) and indexes them.
  ObjectSurface(const TriangleMesh& mesh, int num_samples, uint64_t seed);

  /// #N by 3 sample positions (object frame).
  const Points& points() const { return m_index.points(); }
  /// #N by 3 unit normals of the faces the samples lie on.
  const Points& normals() const { return m_normals; }
  const PointIndex& index() const { return m_index; }
  int size() const { return m_index.size(); }

 private:
  explicit ObjectSurface(struct SurfaceSamples&& samples);

  Points m_normals;
  PointIndex m_index;
};

}  // namespace gears
