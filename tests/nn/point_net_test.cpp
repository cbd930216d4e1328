/// @file
/// @brief LocalPointNet and ObjectEncoder: shapes, masks, fast inference path against the
/// reference forward.
#include <gtest/gtest.h>

#include "gears/nn/joint_init_net.hpp"
#include "gears/nn/local_point_net.hpp"
#include "reference.hpp"

using namespace gears;

namespace {
test::Params params_of(torch::nn::Module& m, const std::string& prefix) {
  test::Params p;
  for (const auto& kv : m.named_parameters()) p.insert(prefix + "." + kv.key(), kv.value());
  return p;
}
}  // namespace

TEST(LocalPointNet, ShapesAndEmptyJoints) {
  for (PointPool pool : {PointPool::kMaskedMean, PointPool::kMaskedMax}) {
    torch::manual_seed(0);
    LocalPointNet net(LocalPointNetOptions().hidden({16, 32, 32}).out(24).pool(pool));
    net->eval();
    const torch::Tensor pts = test::random_local_points(2, 3, 21, 10);
    const torch::Tensor f = net(pts);
    EXPECT_EQ(f.sizes(), (std::vector<std::int64_t>{2, 3, 21, 24}));
    // Joint 0 has no valid point: it pools to zeros, so its feature is the output bias.
    for (int b = 0; b < 2; ++b)
      EXPECT_TRUE(torch::allclose(f[b][1][0], net->named_parameters()["out.bias"], 1e-6, 1e-6));
  }
}

TEST(PointMlp, MaskedMaxIsTheMaxOverTheValidPoints) {
  torch::manual_seed(4);
  PointMlp mlp(PointMlpOptions(7, {16, 32}));
  const torch::Tensor x = test::random_local_points(1, 3, 21, 200, 0.4).reshape({63, 200, 7});
  const torch::Tensor valid = x.select(2, 6).unsqueeze(2) > 0.5;
  // Features are ≥ 0 after the last ReLU, so zeroing the padding leaves the max of the valid.
  const torch::Tensor dense = (mlp->forward(x) * valid).amax(1).detach();
  EXPECT_LT((mlp->forward_pooled(x, PointPool::kMaskedMax, 6) - dense).abs().max().item<double>(),
            1e-6);
  EXPECT_LT((mlp->pooled_inference(x, PointPool::kMaskedMax, 6) - dense).abs().max().item<double>(),
            1e-5);
  // Gradients reach valid points only, and only the points that win some channel's max.
  torch::Tensor xg = x.clone().requires_grad_(true);
  mlp->forward_pooled(xg, PointPool::kMaskedMax, 6).sum().backward();
  const torch::Tensor g = xg.grad().abs().sum(2);  // [63, 200]
  EXPECT_EQ(g.masked_select(~valid.squeeze(2)).max().item<double>(), 0.0);
  EXPECT_GT(g.masked_select(valid.squeeze(2)).max().item<double>(), 0.0);
}

TEST(LocalPointNet, PaddingPointsNeverChangeTheOutput) {
  for (PointPool pool : {PointPool::kMaskedMean, PointPool::kMaskedMax}) {
    torch::manual_seed(1);
    LocalPointNet net(LocalPointNetOptions().hidden({16, 32, 32}).out(24).pool(pool));
    net->eval();
    torch::Tensor pts = test::random_local_points(1, 2, 21, 12);
    for (bool fast : {true, false}) {
      torch::GradMode::set_enabled(!fast);
      const torch::Tensor before = net(pts).detach();
      // Change every padding slot's coordinates, and append more padding slots.
      torch::Tensor changed = pts.clone();
      const torch::Tensor pad = changed.select(-1, 6) < 0.5;
      for (int c = 0; c < 6; ++c) changed.select(-1, c).masked_fill_(pad, 123.0 + c);
      torch::Tensor extra = torch::randn({1, 2, 21, 5, 7}) * 10;
      extra.select(-1, 6).zero_();
      const torch::Tensor after = net(torch::cat({changed, extra}, 3)).detach();
      EXPECT_TRUE(torch::allclose(before, after, 1e-5, 1e-5)) << "fast=" << fast;
      // A valid point does change it.
      torch::Tensor moved = pts.clone();
      const auto idx = torch::nonzero(pts.select(-1, 6)[0][0][5] > 0.5)[0].item<std::int64_t>();
      moved[0][0][5][idx][0] += 0.05;
      EXPECT_FALSE(torch::allclose(before, net(moved).detach(), 1e-5, 1e-5));
    }
    torch::GradMode::set_enabled(true);
  }
}

TEST(LocalPointNet, FastPathEqualsReference) {
  torch::manual_seed(2);
  ModelConfig c;  // paper widths 7 → 64 → 128 → 128 → 128
  LocalPointNet net(LocalPointNetOptions().hidden(c.local_net.hidden).out(c.local_net.out));
  net->eval();
  const test::Params p = params_of(*net, "local_net");
  // K = 300 with chunks that straddle joints; also an all-valid and an all-padding batch.
  for (double share : {0.5, 1.0, 0.0}) {
    const torch::Tensor pts = test::random_local_points(1, 4, 21, 300, share);
    torch::Tensor fast, ref;
    {
      torch::InferenceMode guard;
      fast = net(pts);
    }
    {
      torch::NoGradGuard guard;
      ref = test::ref_local(c, p, pts);
    }
    EXPECT_LT((fast - ref).abs().max().item<double>(), 1e-4) << "share " << share;
  }
}

TEST(ObjectEncoder, FastPathEqualsReferenceAndShapes) {
  torch::manual_seed(3);
  ModelConfig c;
  JointInitNet net(JointInitNetOptions().dropout(0.0));
  net->eval();
  const test::Params p = params_of(*net, "joint_init");
  const torch::Tensor cube = torch::randn({1, 5, 2000, 6}) * 0.1;
  const torch::Tensor traj = torch::randn({1, 5, 252});
  torch::Tensor fast, ref;
  {
    torch::InferenceMode guard;
    fast = net(cube.view({5, 2000, 6}), traj.view({5, 252}));
  }
  EXPECT_EQ(fast.sizes(), (std::vector<std::int64_t>{5, 20, 3}));
  {
    torch::NoGradGuard guard;
    ref = test::ref_joint_init_net(c, p, cube, traj).view({5, 20, 3});
  }
  EXPECT_LT((fast - ref).abs().max().item<double>(), 1e-4);
  // The training path gives the same numbers in eval mode.
  const torch::Tensor slow = net(cube.view({5, 2000, 6}), traj.view({5, 252})).detach();
  EXPECT_LT((slow - ref).abs().max().item<double>(), 1e-4);
}
