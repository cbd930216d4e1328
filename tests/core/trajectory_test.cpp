/// @file
/// @brief Trajectories and sequences: interpolation, resampling, validation errors.
#include "gears/core/trajectory.hpp"

#include <gtest/gtest.h>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/rotation.hpp"
#include "gears/core/sequence.hpp"

using namespace gears;

TEST(Trajectory, InterpolatesAndResamples) {
  Points pos(5, 3), rot(5, 3);
  for (int i = 0; i < 5; ++i) {
    pos.row(i) << 0.1f * i, 0, 0;
    rot.row(i) << 0, 0, 0.2f * i;
  }
  const Trajectory tr = Trajectory::from_arrays(pos, rot, 120.0);
  EXPECT_NEAR(tr.duration(), 4.0 / 120.0, 1e-12);
  const RigidTransform mid = tr.at_frame(1.5);
  EXPECT_NEAR(mid.t.x(), 0.15, 1e-6);
  EXPECT_NEAR(matrix_to_axis_angle(mid.R).z(), 0.3, 1e-6);
  EXPECT_NEAR(tr.at_frame(-3).t.x(), 0.0, 1e-12);  // clamped
  const Trajectory low = tr.resampled(30.0);
  ASSERT_EQ(low.size(), 2);
  EXPECT_NEAR(low.poses[1].t.x(), 0.4, 1e-6);
  EXPECT_NEAR((low.axis_angles().row(1) - Eigen::RowVector3f(0, 0, 0.8f)).norm(), 0, 1e-6);
}

TEST(Trajectory, MismatchedLengthsAreAnError) {
  EXPECT_THROW(Trajectory::from_arrays(Points::Zero(3, 3), Points::Zero(2, 3), 30), Error);
}

TEST(Sequence, ValidateNamesKeyAndFrame) {
  Sequence s;
  s.obj_mesh = "mug.obj";
  s.wrist_pos = Points::Zero(4, 3);
  s.wrist_orient = Points::Zero(4, 3);
  s.obj_transl = Points::Zero(4, 3);
  s.obj_orient = Points::Zero(4, 3);
  EXPECT_NO_THROW(s.validate("a.npz"));
  s.obj_orient(2, 1) = NAN;
  try {
    s.validate("a.npz");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("obj_orient"), std::string::npos) << msg;
    EXPECT_NE(msg.find("frame 2"), std::string::npos) << msg;
  }
  s.obj_orient = Points::Zero(3, 3);
  EXPECT_THROW(s.validate("a.npz"), Error);
}

TEST(Joints, ParentsFormTreeAndChainsMatchParents) {
  for (int k = 1; k < kNumJoints; ++k) EXPECT_LT(kJointParents[k], k == 16 ? 16 : kNumJoints);
  for (const auto& chain : kFingerChains) {
    for (int i = 1; i < 5; ++i) EXPECT_EQ(kJointParents[chain[i]], chain[i - 1]);
  }
  // OpenPose reorder is a permutation.
  std::array<int, kNumJoints> seen{};
  for (int j : kToOpenPose) seen[j]++;
  for (int c : seen) EXPECT_EQ(c, 1);
}
