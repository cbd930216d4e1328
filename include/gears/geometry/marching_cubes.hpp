/// @file
/// @brief Marching cubes: a watertight, consistently oriented triangulation of the zero level
/// set of a scalar field sampled on a regular grid.
#pragma once

#include <vector>

#include "gears/core/types.hpp"

namespace gears {

/// A scalar field sampled on a regular grid: value(i,j,k) = values[i + nx·(j + ny·k)] at
/// origin + spacing·(i,j,k). Negative is inside, positive outside.
struct ScalarGrid {
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();  ///< nx, ny, nz sample counts
  Vec3 origin = Vec3::Zero();                      ///< position of sample (0,0,0), metres
  float spacing = 1.0f;                            ///< distance between samples, metres
  std::vector<float> values;                       ///< nx·ny·nz samples, x fastest

  float at(int i, int j, int k) const { return values[i + dims.x() * (j + dims.y() * k)]; }
};

/// Triangulates the level set {value = iso} of `grid`.
///
/// Vertices lie on grid edges (linear interpolation) and are shared by every triangle that
/// uses them (welded by edge), so the output is watertight and edge-manifold whenever the
/// field is above `iso` on the grid's boundary. Ambiguous cube faces are resolved by the
/// asymptotic decider on the face alone, so neighbouring cubes agree. Triangles are
/// counter-clockwise seen from the positive (outside) side: normals point out.
///
/// @param grid    the sampled field (throws gears::Error when values.size() ≠ nx·ny·nz)
/// @param vertices #V by 3 output positions
/// @param faces    #F by 3 output triangles
void marching_cubes(const ScalarGrid& grid, Points& vertices, Faces& faces, float iso = 0.0f);

}  // namespace gears
