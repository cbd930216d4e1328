/// @file
/// @brief PointIndex against brute force over many sizes and radii, including the empty case.
#include "gears/geometry/point_index.hpp"
#include "geometry/geometry_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "gears/core/error.hpp"

using namespace gears;

namespace {

/// Squared distance summed axis by axis in float, the same arithmetic as the KD-tree's.
float sq_dist(const Points& p, int i, const Vec3& q) {
  float s = 0;
  for (int d = 0; d < 3; ++d) {
    const float diff = q[d] - p(i, d);
    s += diff * diff;
  }
  return s;
}

/// The reference: all points sorted by (distance², index), filtered by bound, capped at k.
std::vector<std::pair<float, int>> brute(const Points& p, const Vec3& q, float bound, int k) {
  std::vector<std::pair<float, int>> all;
  for (int i = 0; i < p.rows(); ++i) {
    const float d = sq_dist(p, i, q);
    if (d <= bound) all.emplace_back(d, i);
  }
  std::sort(all.begin(), all.end());
  if (k >= 0 && static_cast<int>(all.size()) > k) all.resize(k);
  return all;
}

void expect_same(const Neighbours& got, const std::vector<std::pair<float, int>>& want) {
  ASSERT_EQ(got.size(), static_cast<int>(want.size()));
  for (size_t j = 0; j < want.size(); ++j) {
    EXPECT_EQ(got.indices[j], want[j].second) << "rank " << j;
    EXPECT_EQ(got.sq_distances[j], want[j].first) << "rank " << j;
  }
}

}  // namespace

TEST(PointIndex, MatchesBruteForceOverSizesAndRadii) {
  std::mt19937 rng(3);
  for (const int n : {0, 1, 7, 1000, 20000}) {
    const Points pts = test::random_points(n, rng, 0.05f);
    const PointIndex index(pts);
    ASSERT_EQ(index.size(), n);
    std::uniform_real_distribution<float> ur(0.0f, 0.04f);
    std::uniform_int_distribution<int> uk(1, 300);
    const int queries = n > 5000 ? 40 : 100;
    for (int t = 0; t < queries; ++t) {
      const Vec3 q = test::random_points(1, rng, 0.06f).row(0).transpose();
      const float r = ur(rng);
      const int k = uk(rng);
      expect_same(index.radius_query(q, r, k), brute(pts, q, r * r, k));
      expect_same(index.radius_query(q, r, PointIndex::kUnlimited), brute(pts, q, r * r, -1));
      expect_same(index.knn(q, k), brute(pts, q, std::numeric_limits<float>::infinity(), k));
    }
  }
}

TEST(PointIndex, BatchedMatchesSingle) {
  std::mt19937 rng(5);
  const Points pts = test::random_points(4000, rng, 0.05f);
  const PointIndex index(pts);
  const Points queries = test::random_points(300, rng, 0.05f);  // enough to use two threads
  const NeighbourTable ball = index.radius_query_batch(queries, 0.025f, 300);
  const NeighbourTable nn = index.knn_batch(queries, 9);
  ASSERT_EQ(ball.indices.rows(), 300);
  ASSERT_EQ(ball.indices.cols(), 300);
  for (int i = 0; i < queries.rows(); ++i) {
    const Vec3 q = queries.row(i).transpose();
    const Neighbours one = index.radius_query(q, 0.025f, 300);
    ASSERT_EQ(ball.counts[i], one.size());
    for (int j = 0; j < 300; ++j) {
      if (j < one.size()) {
        EXPECT_EQ(ball.indices(i, j), one.indices[j]);
        EXPECT_EQ(ball.sq_distances(i, j), one.sq_distances[j]);
      } else {
        EXPECT_EQ(ball.indices(i, j), -1);
        EXPECT_EQ(ball.sq_distances(i, j), std::numeric_limits<float>::infinity());
      }
    }
    const Neighbours k9 = index.knn(q, 9);
    ASSERT_EQ(nn.counts[i], 9);
    for (int j = 0; j < 9; ++j) EXPECT_EQ(nn.indices(i, j), k9.indices[j]);
  }
}

TEST(PointIndex, TiesAndDuplicatesBreakByIndex) {
  Points pts(5, 3);
  pts << 1, 0, 0, 0, 1, 0, 1, 0, 0, -1, 0, 0, 0, 0, 3;  // four points at distance 1
  const PointIndex index(pts);
  const Neighbours n = index.radius_query(Vec3(0, 0, 0), 1.0f, 3);
  ASSERT_EQ(n.size(), 3);  // the radius is inclusive; the cap keeps the smallest indices
  EXPECT_EQ(n.indices, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(index.radius_query(Vec3(0, 0, 0), 0.999f, 10).size(), 0);
  EXPECT_EQ(index.knn(Vec3(0, 0, 2.9f), 1).indices, std::vector<int>{4});
}

TEST(PointIndex, CopiesThePoints) {
  Points pts(2, 3);
  pts << 0, 0, 0, 1, 1, 1;
  const PointIndex index(pts);
  pts.setConstant(100);  // the caller's matrix changes; the index must not
  EXPECT_EQ(index.knn(Vec3(0.9f, 0.9f, 0.9f), 1).indices, std::vector<int>{1});
  EXPECT_EQ(index.points()(1, 0), 1.0f);
  const PointIndex moved = PointIndex(std::move(const_cast<PointIndex&>(index)));
  EXPECT_EQ(moved.knn(Vec3(0, 0, 0), 2).indices, (std::vector<int>{0, 1}));
}

TEST(PointIndex, EmptyIndexAndEdgeArguments) {
  const PointIndex empty{Points(0, 3)};
  EXPECT_EQ(empty.size(), 0);
  EXPECT_EQ(empty.knn(Vec3(0, 0, 0), 5).size(), 0);
  EXPECT_EQ(empty.radius_query(Vec3(0, 0, 0), 1.0f, 5).size(), 0);
  const NeighbourTable t = empty.radius_query_batch(Points::Zero(4, 3), 1.0f, 2);
  EXPECT_EQ(t.indices.rows(), 4);
  EXPECT_TRUE((t.counts.array() == 0).all());
  EXPECT_TRUE((t.indices.array() == -1).all());

  std::mt19937 rng(1);
  const PointIndex index(test::random_points(10, rng, 1.0f));
  EXPECT_EQ(index.knn(Vec3(0, 0, 0), 50).size(), 10);  // k > N gives all N
  EXPECT_EQ(index.knn(Vec3(0, 0, 0), 0).size(), 0);
  EXPECT_EQ(index.radius_query(Vec3(0, 0, 0), 10.0f, 0).size(), 0);
  EXPECT_THROW(index.radius_query(Vec3(0, 0, 0), -1.0f, 3), Error);
  EXPECT_THROW(index.knn(Vec3(0, 0, 0), -2), Error);
  Points bad = Points::Zero(3, 3);
  bad(1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(PointIndex{bad}, Error);
}
