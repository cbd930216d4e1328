/// @file
/// @brief PointIndex over nanoflann's KD-tree, with a capped, radius-bounded result set.
#include "gears/geometry/point_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nanoflann.hpp>
#include <utility>

#include "gears/core/error.hpp"
#include "parallel.hpp"

namespace gears {
namespace {

/// nanoflann's dataset interface over our row-major points.
struct PointsAdaptor {
  const Points* pts;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(pts->rows()); }
  float kdtree_get_pt(uint32_t i, size_t d) const {
    return (*pts)(i, static_cast<Eigen::Index>(d));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                                 PointsAdaptor, 3, uint32_t>;

/// Keeps the (at most) capacity smallest (distance², index) pairs with distance² ≤ bound.
/// Neither of nanoflann's result sets does both: KNNResultSet has no radius and RadiusResultSet
/// no cap. Ordering by (distance², index) makes the result unique even with ties, so it equals
/// a brute-force sort. Candidates are appended unsorted; when twice the capacity has piled up,
/// nth_element keeps the best `capacity` and the bound tightens to the worst of them, so the
/// cost is amortised O(1) per candidate plus one O(m log m) sort of the survivors at the end
/// (a sorted insertion would cost O(K) per candidate: 300 for the joint-local sensor).
/// A pair is packed into one 64-bit key, distance bits high and index low: the bit patterns of
/// non-negative floats order like the floats, so one integer comparison orders pairs (the
/// sort is a third of a ball query's time; this halves it).
class CappedResultSet {
 public:
  using DistanceType = float;
  using IndexType = uint32_t;
  static constexpr size_t kNoCap = std::numeric_limits<size_t>::max();

  /// capacity must be at least 1 (the caller answers capacity 0 without searching).
  CappedResultSet(float bound, size_t capacity)
      : m_bound(key(bound, std::numeric_limits<uint32_t>::max())),
        m_bound_dist(bound),
        m_capacity(capacity) {
    if (capacity != kNoCap) m_items.reserve(std::min<size_t>(2 * capacity + 32, 4096));
  }

  size_t size() const { return m_items.size(); }
  bool full() const { return m_items.size() >= m_capacity; }

  /// nanoflann accepts a candidate when dist < worstDist(), so return the next float above the
  /// inclusive bound: a point exactly on the sphere, or tied with the current worst, still
  /// reaches addPoint, which decides with the index as tie-break.
  float worstDist() const {
    return std::nextafter(m_bound_dist, std::numeric_limits<float>::infinity());
  }

  bool addPoint(float dist, uint32_t index) {
    const uint64_t k = key(dist, index);
    if (k > m_bound) return true;
    m_items.push_back(k);
    if (m_capacity != kNoCap && m_items.size() >= 2 * m_capacity + 32) shrink();
    return true;
  }

  /// Sorts the survivors and drops all but the best `capacity`.
  void finish() {
    if (m_items.size() > m_capacity) {
      std::nth_element(m_items.begin(), m_items.begin() + static_cast<long>(m_capacity - 1),
                       m_items.end());
      m_items.resize(m_capacity);
    }
    std::sort(m_items.begin(), m_items.end());
  }
  size_t count() const { return m_items.size(); }
  float dist(size_t j) const { return unpack_dist(m_items[j]); }
  uint32_t index(size_t j) const { return static_cast<uint32_t>(m_items[j]); }

 private:
  static uint64_t key(float d, uint32_t i) {
    uint32_t bits;
    std::memcpy(&bits, &d, sizeof bits);
    return (static_cast<uint64_t>(bits) << 32) | i;
  }
  static float unpack_dist(uint64_t k) {
    const uint32_t bits = static_cast<uint32_t>(k >> 32);
    float d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  void shrink() {
    const auto kth = m_items.begin() + static_cast<long>(m_capacity - 1);
    std::nth_element(m_items.begin(), kth, m_items.end());
    m_bound = *kth;  // nothing worse than the current k-th best can make it any more
    m_bound_dist = unpack_dist(m_bound);
    m_items.resize(m_capacity);
  }

  uint64_t m_bound;  // inclusive: a candidate qualifies when key(dist, index) <= m_bound
  float m_bound_dist;
  size_t m_capacity;
  std::vector<uint64_t> m_items;
};

}  // namespace

struct PointIndex::Impl {
  Points points;
  PointsAdaptor adaptor{&points};
  std::unique_ptr<Tree> tree;  // null for an empty point set

  CappedResultSet search(const Vec3& q, float bound, size_t capacity) const {
    CappedResultSet rs(bound, capacity);
    if (tree && capacity > 0) tree->findNeighbors(rs, q.data(), nanoflann::SearchParams());
    rs.finish();
    return rs;
  }
};

PointIndex::PointIndex(const Points& points) : m_impl(std::make_unique<Impl>()) {
  GEARS_CHECK(points.allFinite(), "PointIndex: the points contain NaN or infinite coordinates");
  GEARS_CHECK(points.rows() < std::numeric_limits<int>::max(), "PointIndex: too many points");
  m_impl->points = points;
  if (points.rows() > 0) {
    m_impl->tree =
        std::make_unique<Tree>(3, m_impl->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    m_impl->tree->buildIndex();
  }
}

PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

int PointIndex::size() const {
  return static_cast<int>(m_impl->points.rows());
}
const Points& PointIndex::points() const {
  return m_impl->points;
}

namespace {

Neighbours to_neighbours(const CappedResultSet& rs) {
  Neighbours n;
  n.indices.resize(rs.count());
  n.sq_distances.resize(rs.count());
  for (size_t j = 0; j < rs.count(); ++j) {
    n.indices[j] = static_cast<int>(rs.index(j));
    n.sq_distances[j] = rs.dist(j);
  }
  return n;
}

NeighbourTable make_table(Eigen::Index q, int k) {
  NeighbourTable t;
  t.indices.setConstant(q, k, -1);
  t.sq_distances.setConstant(q, k, std::numeric_limits<float>::infinity());
  t.counts.setZero(q);
  return t;
}

void fill_row(NeighbourTable& t, Eigen::Index row, const CappedResultSet& rs) {
  t.counts[row] = static_cast<int>(rs.count());
  for (size_t j = 0; j < rs.count(); ++j) {
    t.indices(row, static_cast<Eigen::Index>(j)) = static_cast<int>(rs.index(j));
    t.sq_distances(row, static_cast<Eigen::Index>(j)) = rs.dist(j);
  }
}

}  // namespace

Neighbours PointIndex::radius_query(const Vec3& q, float r, int max_k) const {
  GEARS_CHECK(r >= 0, "PointIndex::radius_query: radius must be non-negative, got ", r);
  GEARS_CHECK(max_k >= 0 || max_k == kUnlimited,
              "PointIndex::radius_query: max_k must be >= 0 or kUnlimited, got ", max_k);
  const size_t cap = max_k == kUnlimited ? CappedResultSet::kNoCap : static_cast<size_t>(max_k);
  return to_neighbours(m_impl->search(q, r * r, cap));
}

Neighbours PointIndex::knn(const Vec3& q, int k) const {
  GEARS_CHECK(k >= 0, "PointIndex::knn: k must be non-negative, got ", k);
  return to_neighbours(
      m_impl->search(q, std::numeric_limits<float>::infinity(), static_cast<size_t>(k)));
}

NeighbourTable PointIndex::radius_query_batch(const Points& queries, float r, int max_k) const {
  GEARS_CHECK(r >= 0, "PointIndex::radius_query: radius must be non-negative, got ", r);
  GEARS_CHECK(max_k >= 0, "PointIndex::radius_query (batched): max_k must be >= 0, got ", max_k);
  NeighbourTable t = make_table(queries.rows(), max_k);
  detail::parallel_for(queries.rows(), 64, [&](long b, long e) {
    for (long i = b; i < e; ++i) {
      fill_row(t, i,
               m_impl->search(Vec3(queries.row(i).transpose()), r * r, static_cast<size_t>(max_k)));
    }
  });
  return t;
}

NeighbourTable PointIndex::knn_batch(const Points& queries, int k) const {
  GEARS_CHECK(k >= 0, "PointIndex::knn (batched): k must be non-negative, got ", k);
  NeighbourTable t = make_table(queries.rows(), k);
  const float inf = std::numeric_limits<float>::infinity();
  detail::parallel_for(queries.rows(), 64, [&](long b, long e) {
    for (long i = b; i < e; ++i) {
      fill_row(t, i, m_impl->search(Vec3(queries.row(i).transpose()), inf, static_cast<size_t>(k)));
    }
  });
  return t;
}

}  // namespace gears
