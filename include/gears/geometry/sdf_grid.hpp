/// @file
/// @brief SdfGrid: a signed-distance field sampled on a regular grid, trilinear in between.
#pragma once

#include <limits>
#include <vector>

#include "gears/geometry/mesh_query.hpp"

namespace gears {

/// Signed distance to a mesh (negative inside) sampled at the nodes origin + pitch·(i, j, k)
/// of a grid over the mesh's bounding box grown by a padding, and interpolated trilinearly:
/// the field that static grasp synthesis optimises against. Queries are const, cheap (8 node
/// reads) and thread-safe.
class SdfGrid {
 public:
  SdfGrid() = default;

  /// Samples the mesh's signed distance with node spacing pitch over its bounding box grown by
  /// padding on every side. Distances come from MeshQuery::closest_point, signs from
  /// solid_occupancy (scanline parity with the multi-ray vote where a scanline meets a hole).
  /// Throws gears::Error for an empty mesh, pitch ≤ 0, padding < 0 or more than 2^28 nodes.
  /// With a finite `band`, outside nodes farther than band from the surface hold band instead
  /// of their distance (a lower bound of it) and most of them cost no closest-point search;
  /// inside nodes stay exact. A reader that only asks whether a point is inside or within
  /// m < band − √3·pitch of the surface gets the same answers and, there, the same values and
  /// gradients as from the exact grid (the distance is 1-Lipschitz, so a cell with a node
  /// beyond band lies farther than m everywhere).
  static SdfGrid build(const TriangleMesh& mesh, float pitch, float padding,
                       float band = std::numeric_limits<float>::infinity());
  /// As above with an existing query structure over the mesh.
  static SdfGrid build(const MeshQuery& mesh, float pitch, float padding,
                       float band = std::numeric_limits<float>::infinity());

  /// Trilinear signed distance at p. Outside the grid: the distance from p to the grid box plus
  /// the value at the clamped point, an upper bound of the true distance (the SDF is
  /// 1-Lipschitz) that keeps growing away from the object.
  float value(const Vec3& p) const;
  /// A lower bound of the mesh's signed distance at p, for culling: value(p) inside the grid;
  /// outside it the larger of the distance to the grid box (the mesh lies inside it) and the
  /// value at the clamped point minus the distance to it (the distance is 1-Lipschitz).
  float lower_bound(const Vec3& p) const;
  /// The exact gradient of value(p) (of the trilinear interpolant inside a cell, of the
  /// outside extension beyond the box). About unit length away from the medial axis.
  Vec3 gradient(const Vec3& p) const;
  /// value(p), with gradient(p) written to *grad in the same pass.
  float value_and_gradient(const Vec3& p, Vec3* grad) const { return evaluate(p, grad); }
  /// value for each row of #Q by 3 points.
  Eigen::VectorXf value_batch(const Points& points) const;
  /// #Q by 3 gradients for #Q by 3 points.
  Points gradient_batch(const Points& points) const;

  /// The field of the mesh mirrored in x (x ↦ −x, as a left hand's scene mirrors a right
  /// one's): value(−x, y, z) of the result is value(x, y, z) of this grid, node for node.
  SdfGrid mirrored_x() const;

  /// Position of node (0, 0, 0).
  const Vec3& origin() const { return m_origin; }
  /// Node spacing, metres.
  float pitch() const { return m_pitch; }
  /// Number of nodes along x, y, z (each ≥ 2).
  const Eigen::Vector3i& dims() const { return m_dims; }
  /// Signed distance at node (i, j, k).
  float node(int i, int j, int k) const {
    return m_values[(static_cast<size_t>(k) * m_dims.y() + j) * m_dims.x() + i];
  }
  /// All node values, x fastest.
  const std::vector<float>& values() const { return m_values; }

 private:
  /// Value and gradient of the trilinear interpolant at a point inside the grid box.
  float interpolate(const Vec3& p, Vec3* grad) const;
  float evaluate(const Vec3& p, Vec3* grad) const;

  Vec3 m_origin = Vec3::Zero();
  Vec3 m_max = Vec3::Zero();  // position of the last node
  float m_pitch = 0;
  Eigen::Vector3i m_dims = Eigen::Vector3i::Zero();
  std::vector<float> m_values;
};

}  // namespace gears
