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
      near_cap.bottomRows(1) = (p * (0.051f / p.norm())).transpose();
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
