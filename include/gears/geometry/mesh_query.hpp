/// @file
/// @brief MeshQuery: closest point, distances and inside test against a triangle mesh (Embree).
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "gears/geometry/triangle_mesh.hpp"

namespace gears {

/// The closest surface point of a mesh to a query point.
struct ClosestPoint {
  /// Position on the surface.
  Vec3 point = Vec3::Zero();
  /// Index of the face it lies on; -1 when the mesh has no faces.
  int face = -1;
  /// Euclidean distance from the query; +inf when the mesh has no faces.
  float distance = std::numeric_limits<float>::infinity();
  /// Barycentric weights of point for the face's vertices 0, 1, 2.
  Vec3 barycentric = Vec3::Zero();
};

/// ClosestPoint for many queries, one row each.
struct ClosestPoints {
  /// #Q by 3 surface points.
  Points points;
  /// #Q face indices.
  Eigen::VectorXi faces;
  /// #Q distances.
  Eigen::VectorXf distances;
  /// #Q by 3 barycentric weights.
  Points barycentric;
};

/// One crossing of a ray with the surface.
struct RayHit {
  /// Ray parameter (distance along the unit direction) of the crossing.
  float t;
  /// Face crossed (the first one when several faces meet at the crossing point).
  int face;
  /// True when the ray enters through the face's front (dot(normal, direction) < 0).
  bool front_facing;
};

/// Spatial queries against a fixed triangle mesh through an Embree BVH. The constructor COPIES
/// the mesh (vertices and faces go into Embree's own buffers too), so the query stays valid
/// when the caller's mesh changes or dies. Building is O(F log F); every query is const and
/// safe from several threads at once.
///
/// The inside test is a majority vote of ray parities along kInsideRays fixed directions:
/// a point is inside when most rays cross the surface an odd number of times. Parity needs no
/// consistent orientation, and the vote keeps it right for meshes with small holes (scanned
/// objects): a hole only flips the rays that happen to pass through it, a small fraction of
/// the directions for a small hole. Generalized winding numbers would be smoother still, but
/// cost O(F) per query without a hierarchical approximation; the vote costs kInsideRays BVH
/// traversals.
class MeshQuery {
 public:
  /// Number of ray directions of the inside vote (odd, so there are no ties).
  static constexpr int kInsideRays = 7;

  /// Builds the BVH over the mesh (copied). Throws gears::Error for an invalid mesh.
  explicit MeshQuery(const TriangleMesh& mesh);
  ~MeshQuery();
  MeshQuery(MeshQuery&&) noexcept;
  MeshQuery& operator=(MeshQuery&&) noexcept;
  MeshQuery(const MeshQuery&) = delete;
  MeshQuery& operator=(const MeshQuery&) = delete;

  /// The query's own copy of the mesh.
  const TriangleMesh& mesh() const;

  /// Closest surface point to p (Embree point query with an exact point-triangle distance).
  /// `bound`, when finite, must be at least the distance (e.g. a neighbour's distance plus
  /// their spacing): the search then starts with that radius, which prunes the BVH walk,
  /// and gives the same answer.
  ClosestPoint closest_point(const Vec3& p,
                             float bound = std::numeric_limits<float>::infinity()) const;
  /// closest_point for each row of #Q by 3 points (two threads for large batches).
  ClosestPoints closest_point_batch(const Points& points) const;

  /// Distance from p to the surface.
  float unsigned_distance(const Vec3& p) const;
  /// #Q distances for #Q by 3 points.
  Eigen::VectorXf unsigned_distance_batch(const Points& points) const;

  /// Distance to the surface, negative inside (sign from is_inside).
  float signed_distance(const Vec3& p) const;
  /// #Q signed distances for #Q by 3 points.
  Eigen::VectorXf signed_distance_batch(const Points& points) const;

  /// Whether p is inside the solid bounded by the mesh (majority of ray parities, see above).
  bool is_inside(const Vec3& p) const;
  /// #Q inside flags for #Q by 3 points.
  Eigen::Matrix<bool, Eigen::Dynamic, 1> is_inside_batch(const Points& points) const;

  /// Every crossing of the ray origin + t·direction, 0 < t ≤ t_max, sorted by t. Crossings that
  /// Embree reports more than once (a ray through a shared edge or vertex hits every face there)
  /// are merged when they are at the same t with the same facing, so that the count is the
  /// number of times the ray passes through the surface. direction need not be unit length;
  /// t is in units of its length.
  std::vector<RayHit> ray_hits(const Vec3& origin, const Vec3& direction,
                               float t_max = std::numeric_limits<float>::infinity()) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace gears
