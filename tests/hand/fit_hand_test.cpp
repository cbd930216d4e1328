/// @file
/// @brief Hand fitting: denoising a 120-frame sequence, the timing target, bad input.
#include "gears/hand/fit_hand.hpp"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <random>

#include "gears/core/error.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/pose_hand.hpp"
#include "test_hand.hpp"

namespace gears {
namespace {

/// A smooth 30 fps sequence: the wrist turns and travels, the fingers move between two
/// random poses. Returns the clean joints (T by 63).
MatrixXfR smooth_sequence(const HandModel& m, int T, unsigned seed, Eigen::VectorXf* betas_out,
                          Points* orient_out = nullptr) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  Eigen::VectorXf betas = Eigen::VectorXf::Zero(m.num_betas());
  for (int s = 0; s < std::min(2, m.num_betas()); ++s) betas[s] = 0.8f * n(rng);
  HandTheta a, b;
  for (int i = 0; i < a.size(); ++i) {
    a.data()[i] = 0.35f * n(rng);
    b.data()[i] = 0.35f * n(rng);
  }
  if (m.has_joint_limits()) {
    // Keep the ground truth anatomically possible: the fit penalises leaving the limits.
    for (int d = 0; d < 45; ++d) {
      const float lo = m.joint_limits(d, 0), hi = m.joint_limits(d, 1);
      const float mid = 0.5f * (lo + hi), half = std::max(0.0f, 0.5f * (hi - lo) - 0.05f);
      a(1 + d / 3, d % 3) = std::clamp(a(1 + d / 3, d % 3), mid - half, mid + half);
      b(1 + d / 3, d % 3) = std::clamp(b(1 + d / 3, d % 3), mid - half, mid + half);
    }
  }
  const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
  MatrixXfR joints(T, 63);
  if (orient_out) orient_out->resize(T, 3);
  for (int t = 0; t < T; ++t) {
    const float s = static_cast<float>(t) / static_cast<float>(T - 1);
    HandPose p;
    p.betas = betas;
    p.theta = a + (b - a) * (0.5f - 0.5f * std::cos(static_cast<float>(M_PI) * s));
    p.theta.row(0) = (1.2f * s * axis + Vec3(0.3f, -0.2f, 0.1f)).transpose();
    p.transl = Vec3(0.15f * std::sin(2.0f * s), 0.1f * s, -0.05f * s * s);
    const PosedHand h = pose_hand(m, p);
    joints.row(t) = Eigen::Map<const Eigen::RowVectorXf>(h.joints.data(), 63);
    if (orient_out) orient_out->row(t) = p.theta.row(0);
  }
  if (betas_out) *betas_out = betas;
  return joints;
}

void check_denoising(const HandModel& m) {
  torch::set_num_threads(2);  // this machine's cores; fit_hand picks its own count
  const int T = 120;
  const MatrixXfR clean = smooth_sequence(m, T, 17, nullptr);
  std::mt19937 rng(99);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  MatrixXfR noisy = clean;
  for (int i = 0; i < noisy.size(); ++i) noisy.data()[i] += noise(rng);

  const auto t0 = std::chrono::steady_clock::now();
  const FitResult fit = fit_hand(m, noisy);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const double noisy_err = mpjpe(noisy, clean), fit_err = mpjpe(fit.joints, clean);
  const double noisy_jit = jitter(noisy);
  const double fit_jit = jitter(fit.joints);
  const double clean_jit = jitter(clean);
  std::printf(
      "fit: MPJPE %.2f mm (input %.2f), jitter %.3f mm/f^2 (input %.3f, clean %.3f), "
      "%.3f s, %d evaluations\n",
      1e3 * fit_err, 1e3 * noisy_err, 1e3 * fit_jit, 1e3 * noisy_jit, 1e3 * clean_jit, secs,
      fit.evaluations);
  EXPECT_LT(fit_err, 0.6 * noisy_err);
  EXPECT_LT(fit_jit, 0.25 * noisy_jit);
  EXPECT_EQ(fit.orient.rows(), T);
  EXPECT_EQ(fit.pose.rows(), T);
  EXPECT_EQ(fit.pose.cols(), 45);
  EXPECT_EQ(fit.transl.rows(), T);
  EXPECT_EQ(fit.betas.size(), m.num_betas());
  // The returned parameters reproduce the returned joints through the Eigen posing.
  for (int t : {0, T / 2, T - 1}) {
    HandPose p;
    p.betas = fit.betas;
    p.theta.row(0) = fit.orient.row(t);
    p.theta.bottomRows(15) =
        Eigen::Map<const HandTheta::ConstRowsBlockXpr::PlainObject>(fit.pose.row(t).data(), 15, 3);
    p.transl = fit.transl.row(t).transpose();
    const PosedHand h = pose_hand(m, p);
    const Eigen::RowVectorXf flat = Eigen::Map<const Eigen::RowVectorXf>(h.joints.data(), 63);
    EXPECT_LT((flat - fit.joints.row(t)).cwiseAbs().maxCoeff(), 1e-5f) << "frame " << t;
  }
  EXPECT_EQ(torch::get_num_threads(), 2);  // restored after the fit
}

TEST(FitHand, DenoisesNoisySequence) {
  check_denoising(test::make_test_hand());
}

TEST(FitHand, RejectsBadInput) {
  const HandModel m = test::make_test_hand();
  EXPECT_THROW(fit_hand(m, MatrixXfR(0, 63)), Error);
  EXPECT_THROW(fit_hand(m, MatrixXfR::Zero(4, 60)), Error);
  MatrixXfR j = smooth_sequence(m, 5, 1, nullptr);
  j(3, 10) = std::nanf("");
  try {
    fit_hand(m, j);
    FAIL() << "expected gears::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3"), std::string::npos) << e.what();
  }
}

TEST(FitHand, SingleFrameAndFixedShape) {
  const HandModel m = test::make_test_hand();
  Eigen::VectorXf betas;
  const MatrixXfR clean = smooth_sequence(m, 3, 5, &betas);
  FitOptions opt;
  opt.fit_betas = false;
  opt.init_betas = betas;
  const FitResult one = fit_hand(m, clean.topRows(1), opt);
  EXPECT_EQ(one.betas, betas);
  EXPECT_LT(one.mpjpe, 1e-3);
}

TEST(FitHand, HoldsAGivenOrientation) {
  // The wrist orientation known (an input of synthesis): the fit keeps it exactly, and the
  // knuckles, which only the orientation, shape and wrist place, come out closer to the truth
  // than when the orientation is fitted to noisy joints.
  const HandModel m = test::make_test_hand();
  Eigen::VectorXf betas;
  Points orient;
  const int T = 12;
  const MatrixXfR clean = smooth_sequence(m, T, 7, &betas, &orient);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  MatrixXfR noisy = clean;
  for (int i = 0; i < noisy.size(); ++i) noisy.data()[i] += noise(rng);
  const FitOptions known = with_known_shape(FitOptions(), betas);
  const FitResult held = fit_hand(m, noisy, with_fixed_orientation(known, orient));
  const FitResult free = fit_hand(m, noisy, known);
  EXPECT_LT((held.orient - orient).cwiseAbs().maxCoeff(), 1e-6f);
  auto knuckle_error = [&](const FitResult& f) {
    double sum = 0;
    for (int t = 0; t < T; ++t)
      for (int k : {1, 4, 7, 10, 13})
        sum += (f.joints.block<1, 3>(t, 3 * k) - clean.block<1, 3>(t, 3 * k)).norm();
    return sum / (5 * T);
  };
  EXPECT_LT(knuckle_error(held), knuckle_error(free));
  EXPECT_LT(held.mpjpe, 0.01);  // still fits the targets
  EXPECT_THROW(fit_hand(m, noisy, with_fixed_orientation(known, orient.topRows(T - 1))), Error);
}

TEST(FitHand, AccelerationInTheWristFrameLeavesAHeldGraspAlone) {
  // One finger pose carried by a wrist that swings fast (its orientation held, an input): the
  // world-frame acceleration term (Eq. 14) can only lower the joints' world acceleration, which the
  // wrist causes, by bending the fingers; measured in the wrist frame (and the warm start smoothed
  // there) it sees no finger motion and the grasp fits as it is.
  const HandModel m = test::make_test_hand();
  const int T = 24;
  HandPose p;
  p.betas = Eigen::VectorXf::Zero(m.num_betas());
  for (int j = 1; j < 16; ++j) p.theta.row(j) << 0.0f, 0.0f, 0.3f;
  MatrixXfR joints(T, 63);
  Points orient(T, 3);
  for (int t = 0; t < T; ++t) {  // a quick lift and swing: 0.6 rad and 5 cm in 0.4 s, back
    const float swing = std::sin(2.0f * static_cast<float>(M_PI) * t / 12.0f);
    p.theta.row(0) << 0.3f + 0.6f * swing, 0.05f * t, 0.0f;
    p.transl = Vec3(0.05f * swing, 0.002f * t * t, 0.0f);
    const PosedHand h = pose_hand(m, p);
    joints.row(t) = Eigen::Map<const Eigen::RowVectorXf>(h.joints.data(), 63);
    orient.row(t) = p.theta.row(0);
  }
  FitOptions o = with_fixed_orientation(with_known_shape(FitOptions(), p.betas), orient);
  const FitResult wrist = fit_hand(m, joints, o);  // the default
  o.temporal_in_wrist_frame = false;               // the paper's Eq. 14
  const FitResult world = fit_hand(m, joints, o);
  o.temporal_in_wrist_frame = true;
  EXPECT_LT(wrist.mpjpe, 0.5 * world.mpjpe)
      << "world " << 1e3 * world.mpjpe << " mm, wrist " << 1e3 * wrist.mpjpe << " mm";
  o.w_accel = 0.0f;  // measured in the wrist frame, the term costs the grasp nothing
  const FitResult none = fit_hand(m, joints, o);
  EXPECT_NEAR(wrist.mpjpe, none.mpjpe, 2e-4) << "world " << 1e3 * world.mpjpe;
  auto finger_spread = [&](const FitResult& f) {  // how far the finger pose moves over frames
    return (f.pose.rowwise() - f.pose.colwise().mean()).cwiseAbs().maxCoeff();
  };
  EXPECT_LT(finger_spread(wrist), finger_spread(world));
}

TEST(FitHand, OnWristPutsTheWristJointOnTheInput) {
  // The wrist is an input: the fitted hand is moved so its wrist joint lands exactly on the
  // given positions, and the shifted parameters still pose to the shifted joints.
  const HandModel m = test::make_test_hand();
  const int T = 6;
  Eigen::VectorXf betas;
  const MatrixXfR clean = smooth_sequence(m, T, 11, &betas);
  Points wrist(T, 3);
  for (int t = 0; t < T; ++t)
    wrist.row(t) = clean.block<1, 3>(t, 0) + Eigen::RowVector3f(0.003f, -0.002f, 0.001f * t);
  FitOptions known = with_known_shape(FitOptions(), betas);
  known.hold_wrist_orientation = false;  // fitted, as fit_hand does
  const FitResult plain = fit_hand(m, clean, known);
  const Points no_orient = Points::Zero(T, 3);  // not read: the orientation is fitted
  const FitResult on = fit_hand_on_wrist(m, clean, wrist, no_orient, known);
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((on.joints.block<1, 3>(t, 0) - wrist.row(t)).norm(), 1e-6f) << "frame " << t;
    const Eigen::RowVector3f shift = wrist.row(t) - plain.joints.block<1, 3>(t, 0);
    EXPECT_LT((on.transl.row(t) - plain.transl.row(t) - shift).norm(), 1e-6f);
    const PosedHand h =
        pose_hand(m, make_hand_pose(on.betas, on.orient.row(t).transpose(),
                                    on.pose.row(t).transpose(), on.transl.row(t).transpose()));
    const Eigen::Map<const Eigen::RowVectorXf> posed(h.joints.data(), 63);
    EXPECT_LT((posed - on.joints.row(t)).cwiseAbs().maxCoeff(), 1e-5f) << "frame " << t;
  }
  EXPECT_THROW(fit_hand_on_wrist(m, clean, wrist.topRows(T - 1), no_orient, known), Error);
  EXPECT_THROW(fit_hand_on_wrist(m, clean, wrist, no_orient.topRows(T - 1), known), Error);

  // Held, the hand keeps the given orientation, tilted 0.1 rad off the fitted one.
  known.hold_wrist_orientation = true;
  Points orient = plain.orient;
  orient.col(0).array() += 0.1f;
  const FitResult held = fit_hand_on_wrist(m, clean, wrist, orient, known);
  EXPECT_LT((held.orient - orient).cwiseAbs().maxCoeff(), 1e-6f);
  for (int t = 0; t < T; ++t)
    EXPECT_LT((held.joints.block<1, 3>(t, 0) - wrist.row(t)).norm(), 1e-6f) << "frame " << t;
}

TEST(FitHand, HoldsAGivenWrist) {
  // fixed_wrist: the fitted wrist joint sits on the given positions in every frame, also while
  // the shape is fitted (the translation follows from it), and the rest fits the targets as
  // well as a free fit does (the true wrist is on its target anyway).
  const HandModel m = test::make_test_hand();
  const int T = 6;
  const MatrixXfR clean = smooth_sequence(m, T, 13, nullptr);
  const FitResult free = fit_hand(m, clean);
  FitOptions opt;
  opt.fixed_wrist = Eigen::Map<const Points, 0, Eigen::OuterStride<>>(clean.data(), T, 3,
                                                                      Eigen::OuterStride<>(63));
  const FitResult f = fit_hand(m, clean, opt);
  for (int t = 0; t < T; ++t)
    EXPECT_LT((f.joints.block<1, 3>(t, 0) - opt.fixed_wrist.row(t)).norm(), 1e-6f) << t;
  EXPECT_LT(f.mpjpe, free.mpjpe + 5e-4);
  opt.fixed_wrist = opt.fixed_wrist.topRows(T - 1);
  EXPECT_THROW(fit_hand(m, clean, opt), Error);
}

/// Deepest vertex of the posed hand inside a sphere of radius r at c, per frame (m; 0: none).
std::vector<float> sphere_penetration(const HandModel& m, const FitResult& f, const Vec3& c,
                                      float r) {
  std::vector<float> depth;
  for (Eigen::Index t = 0; t < f.pose.rows(); ++t) {
    const PosedHand h =
        pose_hand(m, make_hand_pose(f.betas, f.orient.row(t).transpose(), f.pose.row(t).transpose(),
                                    f.transl.row(t).transpose()));
    float d = 0;
    for (Eigen::Index v = 0; v < h.verts.rows(); ++v)
      d = std::max(d, r - (h.verts.row(v).transpose() - c).norm());
    depth.push_back(d);
  }
  return depth;
}

TEST(FitHand, PenetrationTermPushesTheHandOutOfTheObject) {
  // Target joints with the index finger's last two phalanges 15 mm deep in a ball: without the
  // term the fit follows them in; with it the hand comes out of the posed ball (the mesh sits
  // at the origin, its pose moves it onto the finger), the more the larger the weight, while
  // the joints away from the ball stay near their targets.
  const HandModel m = test::make_test_hand();
  Eigen::VectorXf betas;
  const int T = 3;  // a held pose
  const MatrixXfR clean = smooth_sequence(m, 2, 5, &betas).topRows(1).replicate(T, 1);
  const float r = 0.02f;
  const Vec3 tip = clean.block<1, 3>(0, 3 * 17).transpose();
  const Vec3 dip = clean.block<1, 3>(0, 3 * 3).transpose();
  const Vec3 c = tip + 0.5f * (dip - tip) + Vec3(0.0f, 0.0f, 0.012f);
  const auto ball = std::make_shared<const SdfGrid>(SdfGrid::build(icosphere(r, 3), 1e-3f, 0.01f));
  std::vector<RigidTransform> poses(T);
  for (RigidTransform& p : poses) p.t = c.cast<double>();
  const FitOptions known = with_known_shape(FitOptions(), betas);
  auto fit_with_weight = [&](float w, int vertices = 0) {
    FitOptions o = known;
    o.w_penetration = w;
    o.penetration_vertices = vertices;
    return fit_hand(m, clean, with_object(o, ball, poses));
  };
  const FitResult plain = fit_with_weight(0.0f), light = fit_with_weight(1.0f),
                  strong = fit_with_weight(10.0f);
  const std::vector<float> before = sphere_penetration(m, plain, c, r);
  const std::vector<float> mid = sphere_penetration(m, light, c, r);
  const std::vector<float> after = sphere_penetration(m, strong, c, r);
  // Half the vertices, spread over the hand, push it out less: on this sparse fixture (rings of
  // four) the unread half stays deeper in (measured 11.5 of 14.8 mm).
  const std::vector<float> half =
      sphere_penetration(m, fit_with_weight(10.0f, m.num_verts() / 2), c, r);
  for (int t = 0; t < T; ++t) {
    EXPECT_GT(before[t], 0.01f) << "frame " << t;  // the targets put the finger in the ball
    EXPECT_LT(mid[t], 0.8f * before[t]) << "frame " << t;
    EXPECT_LT(after[t], 0.25f * before[t]) << "frame " << t;
    EXPECT_LT(half[t], 0.9f * before[t]) << "frame " << t;
    EXPECT_GT(half[t], after[t]) << "frame " << t;
  }
  double far_error = 0;  // the thumb and the ring and little fingers, away from the ball
  for (int t = 0; t < T; ++t)
    for (int k : {7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 19, 20})
      far_error += (strong.joints.block<1, 3>(t, 3 * k) - clean.block<1, 3>(t, 3 * k)).norm();
  EXPECT_LT(far_error / (12 * T), 0.003);
  // At weight 0 the term is absent; poses must cover every frame.
  EXPECT_FALSE(with_object(known, ball, poses).object.sdf);
  FitOptions on = known;
  on.w_penetration = 1.0f;
  EXPECT_THROW(fit_hand(m, clean, with_object(on, ball, {poses[0]})), Error);
}

TEST(FitHand, ThePenetrationFieldsBandLeavesTheFitAsWithTheExactField) {
  // penetration_field is exact only within 1 cm + 2 pitches outside the object
  // (SdfGrid::build's band); the fit reads nothing beyond, so it is the fit of the exact grid.
  const HandModel m = test::make_test_hand();
  Eigen::VectorXf betas;
  const int T = 3;
  const MatrixXfR clean = smooth_sequence(m, 2, 5, &betas).topRows(1).replicate(T, 1);
  const Vec3 tip = clean.block<1, 3>(0, 3 * 17).transpose();
  std::vector<RigidTransform> poses(T);
  for (RigidTransform& p : poses) p.t = (tip + Vec3(0.0f, 0.0f, 0.015f)).cast<double>();
  const TriangleMesh ball = icosphere(0.02f, 3);
  const auto banded = penetration_field(ball);
  ASSERT_EQ(banded->pitch(), 1e-3f);  // 4 cm / 64 below the 1 mm floor
  const auto exact = std::make_shared<const SdfGrid>(SdfGrid::build(ball, 1e-3f, 0.01f));
  ASSERT_NE(banded->values(), exact->values());  // the grid's corners are beyond the band
  FitOptions o = with_known_shape(FitOptions(), betas);
  o.w_penetration = 1.0f;
  const FitResult a = fit_hand(m, clean, with_object(o, banded, poses));
  const FitResult b = fit_hand(m, clean, with_object(o, exact, poses));
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.pose, b.pose);
}

TEST(OpenHand, FitDenoises) {
  const HandModel* open = test::open_right_hand();
  if (!open) GTEST_SKIP() << "assets/hands/open_right.npz not generated yet";
  // Its speed (target < 1 s) is bench/hand_bench's BM_Fit120, not a test's business.
  check_denoising(*open);
}

}  // namespace
}  // namespace gears
