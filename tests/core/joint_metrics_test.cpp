/// @file
/// @brief MPJPE and jitter on known cases.
#include "gears/core/joint_metrics.hpp"

#include <gtest/gtest.h>

#include "gears/core/error.hpp"

using namespace gears;

TEST(JointMetrics, MpjpeOfAKnownOffset) {
  MatrixXfR gt = MatrixXfR::Random(10, 63), pred = gt;
  for (int j = 0; j < 21; ++j) pred(3, 3 * j + 1) += 0.01f * 21;  // one frame off by 21 cm
  EXPECT_NEAR(mpjpe(pred, gt), 0.21 / 10, 1e-6);
  EXPECT_NEAR(mpjpe(gt, gt), 0.0, 1e-12);
  EXPECT_THROW(mpjpe(gt, MatrixXfR::Zero(9, 63)), Error);
}

TEST(JointMetrics, PerJointErrorLocatesTheJointThatIsOff) {
  MatrixXfR gt = MatrixXfR::Random(4, 63), pred = gt;
  pred(0, 3 * 16 + 2) += 0.04f;  // the thumb tip 4 cm off in one of 4 frames
  pred.col(3 * 5) -= Eigen::VectorXf::Constant(4, 0.003f);  // joint 5 off by 3 mm in all
  const std::vector<double> e = per_joint_error(pred, gt);
  ASSERT_EQ(e.size(), 21u);
  for (int j = 0; j < 21; ++j) {
    const double expected = j == 16 ? 0.01 : j == 5 ? 0.003 : 0.0;
    EXPECT_NEAR(e[j], expected, 1e-6) << "joint " << j;
  }
  EXPECT_NEAR(mpjpe(pred, gt), 0.013 / 21, 1e-7);
  EXPECT_EQ(per_joint_error(MatrixXfR(0, 63), MatrixXfR(0, 63)), std::vector<double>(21, 0.0));
}

TEST(JointMetrics, JitterIsZeroForConstantVelocityAndKnownForAccel) {
  MatrixXfR lin(20, 6);
  for (int t = 0; t < 20; ++t) lin.row(t) << 0.01f * t, 0, 0, 0, -0.02f * t, 0;
  EXPECT_NEAR(jitter(lin), 0.0, 1e-7);
  MatrixXfR quad(20, 3);
  for (int t = 0; t < 20; ++t) quad.row(t) << 0.5f * 0.004f * t * t, 0, 0;  // a = 4 mm/frame²
  EXPECT_NEAR(jitter(quad), 0.004, 1e-6);
}
