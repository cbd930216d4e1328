/// @file
/// @brief PointIndex: a KD-tree over 3-D points for radius and k-nearest-neighbour queries.
#pragma once

#include <memory>
#include <vector>

#include "gears/core/types.hpp"

namespace gears {

/// The neighbours of one query, nearest first (ties broken by the smaller index).
struct Neighbours {
  std::vector<int> indices;
  /// Squared Euclidean distances, same order as indices.
  std::vector<float> sq_distances;
  int size() const { return static_cast<int>(indices.size()); }
};

/// The neighbours of many queries, padded to a fixed width K: what a sensor needs to build a
/// masked point tensor. Row q holds counts[q] neighbours, nearest first; the rest of the row is
/// index -1 and squared distance +inf.
struct NeighbourTable {
  /// #Q by K indices into the indexed points, -1 past counts[q].
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> indices;
  /// #Q by K squared distances, +inf past counts[q].
  MatrixXfR sq_distances;
  /// #Q number of valid entries per row.
  Eigen::VectorXi counts;
};

/// A KD-tree (nanoflann, hidden here) over a fixed set of 3-D points. The constructor COPIES
/// the points, so the index stays valid when the caller's matrix changes or dies; building is
/// O(N log N). Queries are const and safe to run from several threads at once. An index over
/// zero points is valid and answers every query with no neighbours.
class PointIndex {
 public:
  /// Passed as max_k to radius_query for "every point within r".
  static constexpr int kUnlimited = -1;

  /// Builds the tree over #N by 3 points (copied).
  explicit PointIndex(const Points& points);
  ~PointIndex();
  PointIndex(PointIndex&&) noexcept;
  PointIndex& operator=(PointIndex&&) noexcept;
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  /// Number of indexed points.
  int size() const;
  /// The indexed points (the index's own copy), #N by 3.
  const Points& points() const;

  /// The at most max_k nearest points with |p − q| ≤ r, nearest first (the ball query of the
  /// joint-local sensor, paper Eq. 5). max_k = kUnlimited returns all of them.
  Neighbours radius_query(const Vec3& q, float r, int max_k) const;
  /// The min(k, N) nearest points, nearest first.
  Neighbours knn(const Vec3& q, int k) const;

  /// radius_query for each row of #Q by 3 queries, padded to max_k (≥ 0) columns. Runs on up
  /// to two threads for large batches.
  NeighbourTable radius_query_batch(const Points& queries, float r, int max_k) const;
  /// knn for each row of #Q by 3 queries, padded to k columns.
  NeighbourTable knn_batch(const Points& queries, int k) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace gears
