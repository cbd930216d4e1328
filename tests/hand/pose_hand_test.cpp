/// @file
/// @brief Posing: zero pose, rigid global motion, shape, Eigen = LibTorch, autograd.
#include "gears/hand/pose_hand.hpp"

#include <gtest/gtest.h>

#include <random>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/hand/torch_hand.hpp"
#include "test_hand.hpp"

namespace gears {
namespace {

HandTheta random_theta(std::mt19937& rng, float scale) {
  std::normal_distribution<float> n(0.0f, scale);
  HandTheta t;
  for (int i = 0; i < t.size(); ++i) t.data()[i] = n(rng);
  return t;
}

torch::Tensor tensor_of(const Points& p) {
  return torch::from_blob(const_cast<float*>(p.data()), {p.rows(), 3}, torch::kFloat32).clone();
}

void check_zero_pose(const HandModel& m) {
  HandPose p;
  const PosedHand h = pose_hand(m, p);
  EXPECT_LT((h.verts - m.v_template).cwiseAbs().maxCoeff(), 1e-7f);
  const Points J = m.J_regressor * m.v_template;
  EXPECT_LT((h.joints.topRows(16) - J).cwiseAbs().maxCoeff(), 1e-7f);
  for (int i = 0; i < kNumFingers; ++i)
    EXPECT_EQ(h.joints.row(kTipJoints[i]), m.v_template.row(m.tip_vertex_ids[i]));
  for (int k = 0; k < 16; ++k) {
    EXPECT_TRUE((h.transforms[k].topLeftCorner<3, 3>().isIdentity(1e-7f)));
    EXPECT_TRUE((h.transforms[k].topRightCorner<3, 1>().isApprox(J.row(k).transpose())));
  }
}

TEST(PoseHand, MakeHandPoseLaysOutOneFrameOfHandKeys) {
  // hand_pose holds joint k's three values at 3k..3k+2, which become theta row k + 1.
  Eigen::VectorXf pose45(45);
  for (int i = 0; i < 45; ++i) pose45[i] = 0.01f * static_cast<float>(i);
  const Eigen::VectorXf betas = Eigen::VectorXf::Constant(2, 0.5f);
  const HandPose p = make_hand_pose(betas, Vec3(1, 2, 3), pose45, Vec3(4, 5, 6));
  EXPECT_EQ(p.betas, betas);
  EXPECT_EQ(p.theta.row(0), Eigen::RowVector3f(1, 2, 3));
  EXPECT_EQ(p.theta.row(5), pose45.segment<3>(12).transpose());
  EXPECT_EQ(p.theta(15, 2), pose45[44]);
  EXPECT_EQ(p.transl, Vec3(4, 5, 6));
  EXPECT_THROW(make_hand_pose(betas, Vec3::Zero(), pose45.head(44), Vec3::Zero()), Error);
}

TEST(PoseHand, PoseHandMotionPosesEveryFrameLikePoseHand) {
  const HandModel m = test::make_test_hand();
  const int T = 3;
  Points orient(T, 3), transl(T, 3);
  MatrixXfR pose(T, 45);
  for (int t = 0; t < T; ++t) {
    orient.row(t) = Eigen::RowVector3f(0.1f * t, -0.2f, 0.3f);
    transl.row(t) = Eigen::RowVector3f(0.01f, 0.02f * t, -0.03f);
    for (int i = 0; i < 45; ++i) pose(t, i) = 0.02f * static_cast<float>((i + t) % 7) - 0.05f;
  }
  const Eigen::VectorXf betas = Eigen::VectorXf::Constant(2, 0.3f);
  const HandMotion motion = pose_hand_motion(m, betas, orient, pose, transl);
  ASSERT_EQ(motion.joints.rows(), T);
  ASSERT_EQ(motion.verts.cols(), 3 * m.num_verts());
  for (int t = 0; t < T; ++t) {
    const PosedHand p =
        pose_hand(m, make_hand_pose(betas, orient.row(t).transpose(), pose.row(t).transpose(),
                                    transl.row(t).transpose()));
    EXPECT_EQ(motion.joints.row(t),
              Eigen::Map<const Eigen::RowVectorXf>(p.joints.data(), p.joints.size()));
    EXPECT_EQ(motion.verts.row(t),
              Eigen::Map<const Eigen::RowVectorXf>(p.verts.data(), p.verts.size()));
  }
  EXPECT_NE(motion.joints.row(0), motion.joints.row(2));
  EXPECT_THROW(pose_hand_motion(m, betas, orient, pose.topRows(2), transl), Error);
  EXPECT_THROW(pose_hand_motion(m, betas, orient, pose, transl.topRows(1)), Error);
}

TEST(PoseHand, ZeroPoseIsTemplate) {
  check_zero_pose(test::make_test_hand());
}

TEST(PoseHand, FixtureRegressorReproducesSkeleton) {
  const HandModel m = test::make_test_hand();
  EXPECT_LT((rest_skeleton(m, Eigen::VectorXf()) - test::fixture_skeleton()).cwiseAbs().maxCoeff(),
            1e-6f);
}

void check_rigid_global(const HandModel& m) {
  std::mt19937 rng(11);
  HandPose base;
  base.betas = Eigen::VectorXf::Zero(m.num_betas());
  base.betas[0] = 0.5f;
  base.theta = random_theta(rng, 0.3f);
  base.theta.row(0).setZero();
  const PosedHand h0 = pose_hand(m, base);
  const Vec3 j0 = h0.joints.row(0).transpose();
  for (int trial = 0; trial < 3; ++trial) {
    HandPose p = base;
    p.theta.row(0) = random_theta(rng, 1.0f).row(0);
    p.transl = Vec3(0.3f * trial, -0.1f, 0.05f);
    const Mat3 R = axis_angle_to_matrix(p.theta.row(0).transpose().cast<double>()).cast<float>();
    const PosedHand h = pose_hand(m, p);
    // The global orientation rotates about the shaped wrist joint, then transl is added.
    for (int v = 0; v < m.num_verts(); ++v) {
      const Vec3 expect = R * (h0.verts.row(v).transpose() - j0) + j0 + p.transl;
      ASSERT_LT((h.verts.row(v).transpose() - expect).norm(), 2e-6f) << "vertex " << v;
    }
    for (int j = 0; j < kNumJoints; ++j) {
      const Vec3 expect = R * (h0.joints.row(j).transpose() - j0) + j0 + p.transl;
      EXPECT_LT((h.joints.row(j).transpose() - expect).norm(), 2e-6f) << "joint " << j;
    }
  }
}

TEST(PoseHand, GlobalRotationAndTranslationAreRigid) {
  check_rigid_global(test::make_test_hand());
}

TEST(PoseHand, ShapeMovesTheRestJoints) {
  const HandModel m = test::make_test_hand();
  HandPose p;
  p.betas = Eigen::Vector2f(1.0f, 0.0f);  // fixture shape 0 scales by 1.1 about the wrist
  const PosedHand h = pose_hand(m, p);
  EXPECT_LT((h.joints - 1.1f * test::fixture_skeleton()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_THROW(
      {
        p.betas = Eigen::VectorXf::Zero(3);
        pose_hand(m, p);
      },
      Error);
}

TEST(PoseHand, PoseBlendShapesAreApplied) {
  // With the fixture's random posedirs the posed mesh differs from pure skinning.
  HandModel m = test::make_test_hand();
  std::mt19937 rng(2);
  HandPose p;
  p.theta = random_theta(rng, 0.5f);
  const PosedHand with = pose_hand(m, p);
  m.posedirs.setZero();
  const PosedHand without = pose_hand(m, p);
  EXPECT_GT((with.verts - without.verts).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_EQ(with.joints, without.joints);  // the fixture's tips carry no pose blend shapes
}

void check_eigen_equals_torch(const HandModel& m, int B) {
  torch::NoGradGuard no_grad;
  TorchHand th(m);
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<HandPose> poses(B);
  auto betas = torch::zeros({B, m.num_betas()});
  auto theta = torch::zeros({B, 16, 3});
  auto transl = torch::zeros({B, 3});
  for (int b = 0; b < B; ++b) {
    poses[b].betas = Eigen::VectorXf::Zero(m.num_betas());
    for (int s = 0; s < m.num_betas(); ++s) poses[b].betas[s] = n(rng);
    poses[b].theta = random_theta(rng, 0.7f);
    if (b == 0) poses[b].theta.setZero();
    poses[b].transl = Vec3(n(rng), n(rng), n(rng)) * 0.1f;
    betas[b] = torch::from_blob(poses[b].betas.data(), {m.num_betas()}).clone();
    theta[b] = torch::from_blob(poses[b].theta.data(), {16, 3}).clone();
    transl[b] = torch::from_blob(poses[b].transl.data(), {3}).clone();
  }
  const TorchHandOutput out = th->forward(betas, theta, transl);
  const auto joints_only = th->joints(betas, theta, transl);
  ASSERT_EQ(out.verts.sizes(), (std::vector<int64_t>{B, m.num_verts(), 3}));
  ASSERT_EQ(out.joints.sizes(), (std::vector<int64_t>{B, 21, 3}));
  ASSERT_EQ(out.transforms.sizes(), (std::vector<int64_t>{B, 16, 4, 4}));
  EXPECT_LT((joints_only - out.joints).abs().max().item<float>(), 1e-6f);
  for (int b = 0; b < B; ++b) {
    const PosedHand h = pose_hand(m, poses[b]);
    EXPECT_LT((out.verts[b] - tensor_of(h.verts)).abs().max().item<float>(), 1e-5f) << b;
    EXPECT_LT((out.joints[b] - tensor_of(h.joints)).abs().max().item<float>(), 1e-5f) << b;
    for (int k = 0; k < 16; ++k) {
      Mat4 T = h.transforms[k];
      const auto t = torch::from_blob(T.data(), {4, 4}).t();  // Eigen is column-major
      EXPECT_LT((out.transforms[b][k] - t).abs().max().item<float>(), 1e-5f) << b << " " << k;
    }
  }
}

TEST(TorchHand, MatchesEigen) {
  check_eigen_equals_torch(test::make_test_hand(), 6);
}

TEST(TorchHand, FewerBetasAndPca) {
  const HandModel m = test::make_test_hand();
  TorchHand th(m);
  torch::NoGradGuard no_grad;
  const auto theta = 0.3 * torch::randn({3, 16, 3});
  const auto transl = torch::randn({3, 3});
  const auto full = th->forward(torch::zeros({3, 2}), theta, transl);
  const auto none = th->forward(torch::zeros({3, 0}), theta, transl);
  EXPECT_LT((full.verts - none.verts).abs().max().item<float>(), 1e-7f);
  // PCA: zero coefficients give hands_mean; decoding equals forward on the decoded pose.
  const auto pca = torch::randn({3, 5});
  const auto orient = theta.index({torch::indexing::Slice(), 0});
  const auto viapca = th->forward_pca(torch::zeros({3, 2}), orient, pca, transl);
  const auto pose = th->pca_to_pose(pca);
  Eigen::VectorXf c(5);
  for (int i = 0; i < 5; ++i) c[i] = pca[1][i].item<float>();
  const Eigen::VectorXf expect = m.hands_components.topRows(5).transpose() * c + m.hands_mean;
  for (int d = 0; d < 45; ++d) EXPECT_NEAR(pose[1][d].item<float>(), expect[d], 1e-5f);
  const auto th2 = torch::cat({orient.unsqueeze(1), pose.view({3, 15, 3})}, 1);
  EXPECT_LT((viapca.verts - th->forward(torch::zeros({3, 2}), th2, transl).verts)
                .abs()
                .max()
                .item<float>(),
            1e-7f);
  EXPECT_THROW(th->forward(torch::zeros({3, 3}), theta, transl), Error);
  EXPECT_THROW(th->forward(torch::zeros({3, 2}), theta.view({3, 48}), transl), Error);
}

TEST(TorchHand, JointsAndVerticesAtPairsMatchForward) {
  // Skinning single (frame, vertex) pairs, each with its nonzero weights, gives forward's
  // joints and those entries of its vertices, with the same gradients in shape, pose and
  // translation (the test hand has pose blend shapes, so that path is covered too); bad ids are
  // an error.
  const HandModel m = test::make_test_hand();
  TorchHand th(m);
  th->to(torch::kFloat64);
  const auto opts = torch::TensorOptions().dtype(torch::kFloat64);
  const auto betas = torch::randn({4, 2}, opts).set_requires_grad(true);
  const auto theta = (0.3 * torch::randn({4, 16, 3}, opts)).set_requires_grad(true);
  const auto transl = torch::randn({4, 3}, opts).set_requires_grad(true);
  const auto frames = torch::tensor({0, 3, 3, 1, 2, 0}, torch::kLong);
  const auto ids = torch::tensor({5, 0, 7, 7, 2, m.num_verts() - 1}, torch::kLong);
  const auto full = th->forward(betas, theta, transl);
  const auto expected = full.verts.index({frames, ids});
  const auto [joints, verts] = th->joints_and_vertices_at(frames, ids, betas, theta, transl);
  EXPECT_LT((joints - full.joints).abs().max().item<double>(), 1e-12);
  EXPECT_LT((verts - expected).abs().max().item<double>(), 1e-12);
  const auto w = torch::randn({6, 3}, opts);
  const auto g_full = torch::autograd::grad({(expected * w).sum()}, {betas, theta, transl});
  const auto g_pairs = torch::autograd::grad({(verts * w).sum()}, {betas, theta, transl});
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);  // 0 betas, 1 theta, 2 transl
    EXPECT_GT(g_full[i].abs().max().item<double>(), 1e-3);
    EXPECT_LT((g_full[i] - g_pairs[i]).abs().max().item<double>(), 1e-10);
  }

  EXPECT_THROW(
      th->joints_and_vertices_at(torch::tensor({int64_t{0}}),
                                 torch::tensor({int64_t{m.num_verts()}}), betas, theta, transl),
      Error);
  EXPECT_THROW(th->joints_and_vertices_at(torch::tensor({int64_t{4}}), torch::tensor({int64_t{0}}),
                                          betas, theta, transl),
               Error);
  EXPECT_THROW(th->joints_and_vertices_at(torch::tensor({int64_t{0}, int64_t{1}}),
                                          torch::tensor({int64_t{0}}), betas, theta, transl),
               Error);
}

TEST(TorchHand, JointsNodeMatchesForwardInValueAndGradient) {
  // joints() runs as one autograd node with its backward written out; forward() is the
  // op-by-op graph. Same joints and the same gradients in shape (also with fewer betas than the
  // hand has), pose (a zero rotation among them: the Taylor branch) and translation, in double
  // and in float. The test hand has pose blend shapes, so their path is covered too.
  const HandModel m = test::make_test_hand();
  for (const auto dtype : {torch::kFloat64, torch::kFloat32}) {
    for (const int S : {m.num_betas(), 1}) {
      SCOPED_TRACE(std::string(dtype == torch::kFloat64 ? "double" : "float") + ", " +
                   std::to_string(S) + " betas");
      TorchHand th(m);
      th->to(dtype);
      const auto opts = torch::TensorOptions().dtype(dtype);
      torch::manual_seed(3);
      const auto betas = torch::randn({5, S}, opts).set_requires_grad(true);
      auto theta = 0.6 * torch::randn({5, 16, 3}, opts);
      theta.index_put_({2, 4}, 0.0);
      theta.set_requires_grad(true);
      const auto transl = (0.1 * torch::randn({5, 3}, opts)).set_requires_grad(true);
      const auto w = torch::randn({5, 21, 3}, opts);
      const auto reference = th->forward(betas, theta, transl).joints;
      const auto joints = th->joints(betas, theta, transl);
      ASSERT_EQ(joints.scalar_type(), dtype);
      const double tol = dtype == torch::kFloat64 ? 1e-12 : 2e-6;
      EXPECT_LT((joints - reference).abs().max().item<double>(), tol);
      const auto g_ref = torch::autograd::grad({(reference * w).sum()}, {betas, theta, transl});
      const auto g = torch::autograd::grad({(joints * w).sum()}, {betas, theta, transl});
      for (int i = 0; i < 3; ++i) {
        SCOPED_TRACE(i);  // 0 betas, 1 theta, 2 transl
        ASSERT_EQ(g[i].sizes(), g_ref[i].sizes());
        EXPECT_GT(g_ref[i].abs().max().item<double>(), 1e-3);
        EXPECT_LT((g[i] - g_ref[i]).abs().max().item<double>(),
                  (dtype == torch::kFloat64 ? 1e-10 : 1e-4) *
                      std::max(1.0, g_ref[i].abs().max().item<double>()));
      }
    }
  }
}

TEST(TorchHand, GradientsMatchFiniteDifferences) {
  const HandModel m = test::make_test_hand();
  TorchHand th(m);
  th->to(torch::kFloat64);
  auto opts = torch::TensorOptions().dtype(torch::kFloat64);
  auto betas = (0.5 * torch::randn({2, 2}, opts)).requires_grad_();
  auto theta = (0.5 * torch::randn({2, 16, 3}, opts));
  theta.index_put_({1, 3}, 0.0);  // a joint at exactly zero rotation: the Taylor branch
  theta.requires_grad_();
  auto transl = (0.1 * torch::randn({2, 3}, opts)).requires_grad_();
  const auto wv = torch::randn({2, m.num_verts(), 3}, opts);
  const auto wj = torch::randn({2, 21, 3}, opts);
  auto f = [&](const torch::Tensor& b, const torch::Tensor& t, const torch::Tensor& tr) {
    const auto o = th->forward(b, t, tr);
    return (o.verts * wv).sum() + (o.joints * wj).sum() + o.transforms.sum();
  };
  f(betas, theta, transl).backward();
  const double h = 1e-6;
  torch::NoGradGuard no_grad;
  auto check = [&](torch::Tensor x, const torch::Tensor& grad, const char* name) {
    auto flat = x.view(-1);
    auto gflat = grad.reshape(-1);
    for (int64_t i = 0; i < flat.numel(); ++i) {
      const double x0 = flat[i].item<double>();
      flat[i] = x0 + h;
      const double fp = f(betas, theta, transl).item<double>();
      flat[i] = x0 - h;
      const double fm = f(betas, theta, transl).item<double>();
      flat[i] = x0;
      const double fd = (fp - fm) / (2 * h);
      EXPECT_NEAR(gflat[i].item<double>(), fd, 1e-5 * std::max(1.0, std::abs(fd)))
          << name << "[" << i << "]";
    }
  };
  check(betas, betas.grad(), "betas");
  check(theta, theta.grad(), "theta");
  check(transl, transl.grad(), "transl");
}

TEST(OpenHand, PosingKeyTests) {
  const HandModel* open = test::open_right_hand();
  if (!open) GTEST_SKIP() << "assets/hands/open_right.npz not generated yet";
  check_zero_pose(*open);
  check_rigid_global(*open);
  check_eigen_equals_torch(*open, 3);
  check_eigen_equals_torch(open->mirrored(), 2);
}

}  // namespace
}  // namespace gears
