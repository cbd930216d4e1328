/// @file
/// @brief Metrics on known cases.
#include "gears/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <random>

#include "gears/core/error.hpp"
#include "gears/geometry/primitives.hpp"

using namespace gears;

TEST(Metrics, ContactMapAndIoU) {
  const ObjectSurface surface(icosphere(0.05f, 3), 2000, 1);
  // A "hand" of points 1 mm outside the +x cap of the sphere, and one far away.
  Points near_cap(0, 3);
  for (int i = 0; i < surface.size(); ++i) {
    const Vec3 p = surface.points().row(i);
    if (p.x() > 0.04f) {
      near_cap.conservativeResize(near_cap.rows() + 1, 3);
      const Vec3 q = p * (0.051f / p.norm());
      near_cap.row(near_cap.rows() - 1) << q.x(), q.y(), q.z();
    }
  }
  const std::vector<uint8_t> cap = contact_map(surface, near_cap);
  int n = 0, wrong = 0;
  for (int i = 0; i < surface.size(); ++i) {
    n += cap[i];
    // Every contact lies on or near the cap (x > 0.04 minus the 2 mm reach).
    wrong += cap[i] && surface.points()(i, 0) < 0.035f;
  }
  EXPECT_GT(n, 0);
  EXPECT_EQ(wrong, 0);
  const std::vector<uint8_t> none = contact_map(surface, Points::Constant(5, 3, 1.0f));
  EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);

  ContactIoU iou;
  iou.add_frame(cap, cap);   // 1
  iou.add_frame(none, cap);  // 0
  iou.add_frame(cap, none);  // no ground-truth contact: skipped
  EXPECT_EQ(iou.frames_with_contact(), 2);
  EXPECT_NEAR(iou.mean(), 0.5, 1e-12);
}

TEST(Metrics, ContactMapEqualsBruteForce) {
  // Hands of random points around one side of the sphere, some within the 2 mm threshold of
  // the surface: the map (which only queries samples near the hand's box) marks exactly the
  // samples with a point within the threshold.
  const ObjectSurface surface(icosphere(0.05f, 3), 2000, 1);
  std::mt19937 rng(4);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> shell(0.047f, 0.056f);
  for (int trial = 0; trial < 4; ++trial) {
    Points hand(200, 3);
    for (int i = 0; i < hand.rows(); ++i) {
      Vec3 d(n(rng) + 2.0f * trial - 3.0f, n(rng), n(rng));
      hand.row(i) = (d.normalized() * shell(rng)).transpose();
    }
    const std::vector<uint8_t> map = contact_map(surface, hand, 0.002f);
    int contacts = 0;
    for (int s = 0; s < surface.size(); ++s) {
      const float d2 =
          (hand.rowwise() - surface.points().row(s)).rowwise().squaredNorm().minCoeff();
      EXPECT_EQ(map[s], d2 <= 0.002f * 0.002f ? 1 : 0) << "trial " << trial << " sample " << s;
      contacts += map[s];
    }
    EXPECT_GT(contacts, 0) << trial;
    EXPECT_LT(contacts, surface.size() / 2) << trial;
  }
}
