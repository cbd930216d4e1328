/// @file
/// @brief Analytic IK: FK(IK(FK(θ))) round trip, template frames, Eigen = LibTorch, errors.
#include "gears/hand/ik.hpp"

#include <gtest/gtest.h>

#include <random>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/hand/torch_ik.hpp"
#include "test_hand.hpp"

namespace gears {
namespace {

/// A random pose whose local rotations have no twist about their template bones (axis ⟂ the
/// bone): exactly what the IK can recover.
HandPose twist_free_pose(const HandModel& m, std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(-1.2f, 1.2f);
  HandPose p;
  p.betas = Eigen::VectorXf::Zero(m.num_betas());
  for (int s = 0; s < std::min(2, m.num_betas()); ++s) p.betas[s] = n(rng);
  p.theta.row(0) = Vec3(n(rng), n(rng), n(rng)).transpose();
  const Points rest = rest_skeleton(m, p.betas);
  for (const auto& chain : kFingerChains) {
    for (int i = 1; i <= 3; ++i) {
      const Vec3 bone = (rest.row(chain[i + 1]) - rest.row(chain[i])).transpose().normalized();
      Vec3 axis = bone.cross(Vec3(n(rng), n(rng), n(rng))).normalized();
      p.theta.row(chain[i]) = (u(rng) * axis).transpose();
    }
  }
  p.transl = Vec3(n(rng), n(rng), n(rng)) * 0.2f;
  return p;
}

/// `tip_tol` / `distal_tol` loosen only what depends on the tip vertices: a hand whose tip
/// vertices are not rigidly bound to the last finger joint (weights < 1) moves them off the
/// skeleton's bone line, which the joint-only IK cannot see.
void check_round_trip(const HandModel& m, int trials, float tip_tol = 1e-4f,
                      float distal_tol = 1e-4f) {
  const float tol = 1e-4f;
  std::mt19937 rng(21);
  for (int t = 0; t < trials; ++t) {
    const HandPose p = twist_free_pose(m, rng);
    const PosedHand h = pose_hand(m, p);
    const Points rest = rest_skeleton(m, p.betas);
    const IkResult ik = solve_ik(h.joints, rest, t);
    HandPose q;
    q.betas = p.betas;
    q.theta = ik.theta();
    q.transl = ik_translation(h.joints, rest);
    const PosedHand h2 = pose_hand(m, q);
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_LT((h2.joints.row(j) - h.joints.row(j)).norm(), j < kNumSkinJoints ? tol : tip_tol)
          << "trial " << t << " joint " << j;
    for (int k = 0; k < kNumSkinJoints; ++k) {
      const bool distal = k % 3 == 0 && k > 0;  // 3, 6, 9, 12, 15: their bone ends at a tip
      const Mat3 R = axis_angle_to_matrix(p.theta.row(k).transpose().cast<double>()).cast<float>();
      EXPECT_LT((ik.rotations[k] - R).cwiseAbs().maxCoeff(), distal ? distal_tol : tol)
          << "rotation " << k;
      EXPECT_LT((ik.frames[k] - h.transforms[k]).cwiseAbs().maxCoeff(), distal ? distal_tol : tol)
          << "frame " << k;
    }
    for (int i = 0; i < kNumFingers; ++i) {
      const int tip = kTipJoints[i];
      const Mat4& F = ik.frames[tip];
      const Mat3 Rp = ik.frames[kJointParents[tip]].topLeftCorner<3, 3>();
      EXPECT_LT((F.topLeftCorner<3, 3>() - Rp).cwiseAbs().maxCoeff(), 1e-6f);
      EXPECT_LT((F.topRightCorner<3, 1>() - h.joints.row(tip).transpose()).norm(), 1e-6f);
    }
  }
}

TEST(Ik, RoundTripTwistFree) {
  check_round_trip(test::make_test_hand(), 20, 1e-4f);
}

TEST(Ik, RoundTripLeftHand) {
  check_round_trip(test::make_test_hand().mirrored(), 5, 1e-4f);
}

TEST(Ik, FramesPutTemplateBonesOnTargets) {
  // Eq. 3 for arbitrary (noisy, twisted) input: every finger bone's template direction,
  // rotated by its joint's frame, points along the target bone.
  const HandModel m = test::make_test_hand();
  std::mt19937 rng(4);
  std::normal_distribution<float> n(0.0f, 0.004f);
  HandPose p;
  p.theta.setRandom();
  Points j = pose_hand(m, p).joints;
  for (int i = 0; i < j.size(); ++i) j.data()[i] += n(rng);
  const Points rest = rest_skeleton(m, Eigen::VectorXf());
  const IkResult ik = solve_ik(j, rest);
  for (const auto& chain : kFingerChains) {
    for (int i = 1; i <= 3; ++i) {
      const int k = chain[i], c = chain[i + 1];
      const Vec3 bar = (rest.row(c) - rest.row(k)).transpose().normalized();
      const Vec3 tgt = (j.row(c) - j.row(k)).transpose().normalized();
      EXPECT_GT((ik.frames[k].topLeftCorner<3, 3>() * bar).dot(tgt), 1.0f - 1e-5f);
    }
  }
  for (int k = 0; k < kNumJoints; ++k) {
    EXPECT_TRUE(is_rotation(ik.frames[k].topLeftCorner<3, 3>().cast<double>(), 1e-5));
    EXPECT_LT((ik.frames[k].topRightCorner<3, 1>() - j.row(k).transpose()).norm(), 1e-7f);
  }
}

torch::Tensor tensor_of(const Points& p) {
  return torch::from_blob(const_cast<float*>(p.data()), {p.rows(), 3}, torch::kFloat32).clone();
}

TEST(Ik, BatchedEqualsEigen) {
  const HandModel m = test::make_test_hand();
  std::mt19937 rng(9);
  std::normal_distribution<float> n(0.0f, 0.003f);
  const Points rest = rest_skeleton(m, Eigen::VectorXf());
  const int B = 12;
  auto joints = torch::zeros({B, 21, 3});
  std::vector<IkResult> ref;
  for (int b = 0; b < B; ++b) {
    HandPose p = twist_free_pose(m, rng);
    p.betas.setZero();
    Points j = pose_hand(m, p).joints;
    if (b % 2)
      for (int i = 0; i < j.size(); ++i) j.data()[i] += n(rng);  // twisted / inconsistent
    if (b == 5) j.row(3) = j.row(2) - (j.row(17) - j.row(3));    // a fully bent-back joint
    joints[b] = tensor_of(j);
    ref.push_back(solve_ik(j, rest, b));
  }
  for (IkBackend backend : {IkBackend::kTensor, IkBackend::kEigen}) {
    const TorchIkResult out = solve_ik_batched(joints, tensor_of(rest), backend);
    ASSERT_EQ(out.rotations.sizes(), (std::vector<int64_t>{B, 16, 3, 3}));
    ASSERT_EQ(out.frames.sizes(), (std::vector<int64_t>{B, 21, 4, 4}));
    for (int b = 0; b < B; ++b) {
      for (int k = 0; k < kNumSkinJoints; ++k) {
        Mat3 R = ref[b].rotations[k];
        const auto r = torch::from_blob(R.data(), {3, 3}).t();
        EXPECT_LT((out.rotations[b][k] - r).abs().max().item<float>(), 2e-5f) << b << " " << k;
      }
      for (int k = 0; k < kNumJoints; ++k) {
        Mat4 F = ref[b].frames[k];
        const auto f = torch::from_blob(F.data(), {4, 4}).t();
        EXPECT_LT((out.frames[b][k] - f).abs().max().item<float>(), 2e-5f) << b << " " << k;
      }
    }
    // Double precision works too.
    const auto out64 = solve_ik_batched(joints.to(torch::kFloat64), tensor_of(rest), backend);
    EXPECT_EQ(out64.frames.scalar_type(), torch::kFloat64);
    EXPECT_LT((out64.frames.to(torch::kFloat32) - out.frames).abs().max().item<float>(), 2e-5f);
  }
}

void expect_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    FAIL() << "expected gears::Error";
  } catch (const Error& e) {
    for (const auto& s : parts)
      EXPECT_NE(std::string(e.what()).find(s), std::string::npos) << e.what();
  }
}

TEST(Ik, DegenerateInputNamesJointAndFrame) {
  const HandModel m = test::make_test_hand();
  const Points rest = rest_skeleton(m, Eigen::VectorXf());
  Points j = pose_hand(m, HandPose()).joints;
  Points nan = j;
  nan(7, 1) = std::nanf("");
  expect_error([&] { solve_ik(nan, rest, 42); }, {"joint 7", "frame 42"});
  Points zero = j;
  zero.row(5) = zero.row(4);
  expect_error([&] { solve_ik(zero, rest, 3); }, {"joint 5", "frame 3", "zero length"});

  for (IkBackend backend : {IkBackend::kTensor, IkBackend::kEigen}) {
    auto batch = torch::stack({tensor_of(j), tensor_of(j), tensor_of(nan)});
    expect_error([&] { solve_ik_batched(batch, tensor_of(rest), backend); },
                 {"joint 7", "frame 2"});
    batch = torch::stack({tensor_of(j), tensor_of(zero)});
    expect_error([&] { solve_ik_batched(batch, tensor_of(rest), backend); },
                 {"joint 5", "frame 1"});
  }
}

TEST(OpenHand, IkRoundTrip) {
  const HandModel* open = test::open_right_hand();
  if (!open) GTEST_SKIP() << "assets/hands/open_right.npz not generated yet";
  // Its tip vertices carry 2–4 % weight on the middle phalanx, so tips round-trip to ~1 mm
  // and distal rotations to a few degrees; the 16 skinned joints and other frames to 1e-4.
  check_round_trip(*open, 10, 2e-3f, 0.06f);
}

}  // namespace
}  // namespace gears

namespace gears {
namespace {

/// Wrist-relative joints (the wrist row becomes zero).
Points about_wrist(Points j) {
  const Eigen::RowVector3f w = j.row(0);
  for (int k = 0; k < kNumJoints; ++k) j.row(k) -= w;
  return j;
}

TEST(OpenHand, RetargetMovesAPoseToAnotherShape) {
  const HandModel* open = test::open_right_hand();
  if (!open) GTEST_SKIP() << "assets/hands/open_right.npz not generated yet";
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  const Points mean_rest = rest_skeleton(*open, Eigen::VectorXf::Zero(open->num_betas()));
  float worst = 0, worst_tip = 0, moved = 0;
  for (int trial = 0; trial < 8; ++trial) {
    HandPose shaped = twist_free_pose(*open, rng);
    for (int s = 0; s < open->num_betas(); ++s) shaped.betas[s] = n(rng);
    HandPose mean = shaped;
    mean.betas.setZero();
    const Points from = pose_hand(*open, shaped).joints;
    const Points to = about_wrist(pose_hand(*open, mean).joints);
    const Points rest = rest_skeleton(*open, shaped.betas);
    const Points out = about_wrist(retarget_joints(from, rest, mean_rest));
    for (int k = 1; k < kNumJoints; ++k) {
      const float e = (out.row(k) - to.row(k)).norm();
      (k >= 16 ? worst_tip : worst) = std::max(k >= 16 ? worst_tip : worst, e);
      moved = std::max(moved, (about_wrist(from).row(k) - to.row(k)).norm());
    }
    // Back again, and the identity on equal skeletons.
    const Points back = retarget_joints(retarget_joints(from, rest, mean_rest), mean_rest, rest);
    EXPECT_LT((back - from).cwiseAbs().maxCoeff(), 1e-4f);
    EXPECT_LT((retarget_joints(from, rest, rest) - from).cwiseAbs().maxCoeff(), 1e-6f);
  }
  EXPECT_GT(moved, 5e-3f) << "the shapes should differ by millimetres";
  EXPECT_LT(worst, 2e-4f);
  EXPECT_LT(worst_tip, 2e-3f);  // tips are skinned vertices, see IkRoundTrip
}

}  // namespace
}  // namespace gears
