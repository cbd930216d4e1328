/// @file
/// @brief bend_fingers: a known bend, and what it must keep.
#include "gears/train/finger_bending.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"

using namespace gears;

namespace {
/// Five straight fingers along +x, 1 cm apart in y, with 3 cm bones.
Points straight_hand() {
  Points j = Points::Zero(kNumJoints, 3);
  for (size_t f = 0; f < kFingerChains.size(); ++f)
    for (size_t i = 1; i < kFingerChains[f].size(); ++i)
      j.row(kFingerChains[f][i]) << 0.06f + 0.03f * (i - 1), 0.01f * f, 0.0f;
  return j;
}
}  // namespace

TEST(FingerBending, ZeroBendsChangeNothing) {
  const Points j = straight_hand();
  EXPECT_EQ(bend_fingers(j, FingerBends::Zero(kNumJoints, 3)), j);
}

TEST(FingerBending, AQuarterTurnAtTheKnuckleTurnsTheWholeFinger) {
  const Points j = straight_hand();
  FingerBends b = FingerBends::Zero(kNumJoints, 3);
  const auto& index = kFingerChains[0];
  b.row(index[1]) << 0.0f, 0.0f, static_cast<float>(M_PI / 2);  // about z at the knuckle
  const Points out = bend_fingers(j, b);
  for (size_t i = 2; i < index.size(); ++i) {
    const Vec3 expected = j.row(index[1]).transpose() + Vec3(0, 0.03f * (i - 1), 0);
    EXPECT_LT((out.row(index[i]).transpose() - expected).norm(), 1e-6) << "joint " << index[i];
  }
  // The other fingers do not move.
  for (size_t f = 1; f < kFingerChains.size(); ++f)
    for (int k : kFingerChains[f]) EXPECT_EQ(out.row(k), j.row(k));
}

TEST(FingerBending, KeepsBonesWristAndKnuckles) {
  const Points j = straight_hand();
  FingerBends b = FingerBends::Random(kNumJoints, 3) * 0.5f;
  const Points out = bend_fingers(j, b);
  EXPECT_GT((out - j).norm(), 1e-3);  // something moved
  for (const auto& chain : kFingerChains) {
    EXPECT_EQ(out.row(chain[0]), j.row(chain[0]));
    EXPECT_EQ(out.row(chain[1]), j.row(chain[1]));
    for (size_t i = 1; i < chain.size(); ++i)
      EXPECT_NEAR((out.row(chain[i]) - out.row(chain[i - 1])).norm(),
                  (j.row(chain[i]) - j.row(chain[i - 1])).norm(), 1e-6);
  }
  EXPECT_THROW(bend_fingers(Points::Zero(20, 3), b), Error);
}
