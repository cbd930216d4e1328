/// @file
/// @brief JointDisplacementNet (Eq. 11) and GearsModel: fast inference against the reference
/// forward, ablations, the detach before IK, overfitting a tiny problem.
#include "gears/nn/gears_model.hpp"

#include <gtest/gtest.h>

#include "gears/core/error.hpp"
#include "reference.hpp"

using namespace gears;

namespace {

struct Inputs {
  torch::Tensor cube, traj, gt;
  LocalSensing sensing;
};

Inputs random_inputs(const ModelConfig& c, std::int64_t B, std::int64_t T, double share = 0.6) {
  Inputs in;
  in.cube = torch::randn({B, T, c.cube.num_points, 6}) * 0.1;
  in.traj = torch::randn({B, T, c.trajectory.feature_dim()});
  in.sensing.points = test::random_local_points(B, T, 21, c.local.max_points, share);
  in.sensing.rotations = test::random_rotations({B, T, 21});
  in.sensing.origins = torch::randn({B, T, 21, 3}) * 0.05;
  in.gt = torch::randn({B, T, 21, 3}) * 0.05;
  in.gt.select(2, 0).zero_();
  return in;
}

}  // namespace

TEST(JointDisplacementNet, Eq11RotatesTheTemplateDisplacement) {
  torch::manual_seed(4);
  JointDisplacementNet net(JointDisplacementNetOptions().d_model(32).heads(2).ffn(64).dropout(0));
  net->eval();
  const torch::Tensor x = torch::randn({2, 5, 21, 32});
  const torch::Tensor dbar = net->local_displacements(x);
  const torch::Tensor eye = torch::eye(3).expand({2, 5, 21, 3, 3});
  EXPECT_TRUE(torch::allclose(net(x, eye), dbar, 1e-6, 1e-6));
  // A quarter turn about z: (a, b, c) → (−b, a, c).
  const torch::Tensor rz =
      torch::tensor({0.f, -1.f, 0.f, 1.f, 0.f, 0.f, 0.f, 0.f, 1.f}).view({3, 3});
  const torch::Tensor d = net(x, rz.expand({2, 5, 21, 3, 3}));
  EXPECT_TRUE(torch::allclose(d.select(-1, 0), -dbar.select(-1, 1), 1e-6, 1e-6));
  EXPECT_TRUE(torch::allclose(d.select(-1, 1), dbar.select(-1, 0), 1e-6, 1e-6));
  EXPECT_TRUE(torch::allclose(d.select(-1, 2), dbar.select(-1, 2), 1e-6, 1e-6));
  // Random per-joint rotations keep the length.
  const torch::Tensor R = test::random_rotations({2, 5, 21});
  EXPECT_TRUE(torch::allclose(net(x, R).norm(2, -1), dbar.norm(2, -1), 1e-5, 1e-5));
}

TEST(JointDisplacementNet, PositionCodeMatchesDefinition) {
  const torch::Tensor pe = position_code_2d(30, 21, 256);
  EXPECT_EQ(pe.sizes(), (std::vector<std::int64_t>{30, 21, 256}));
  EXPECT_LT((pe - test::ref_position_code(30, 21, 256)).abs().max().item<double>(), 1e-5);
  // Frames differ in the first half only, joints in the second half only.
  EXPECT_TRUE(torch::equal(pe[3][4].narrow(0, 128, 128), pe[7][4].narrow(0, 128, 128)));
  EXPECT_TRUE(torch::equal(pe[3][4].narrow(0, 0, 128), pe[3][9].narrow(0, 0, 128)));
}

TEST(GearsModel, FastInferenceEqualsReferenceAtPaperSizes) {
  torch::manual_seed(5);
  ModelConfig c;  // paper sizes
  GearsModel model(c);
  model->eval();
  test::Params p = model->named_parameters();
  const Inputs in = random_inputs(c, 1, 6);
  torch::Tensor init, refined, rinit, rrefined;
  {
    torch::InferenceMode guard;
    init = model->init_forward(in.cube, in.traj);
    refined = model->refine_forward(in.sensing, init);
  }
  {
    torch::NoGradGuard guard;
    rinit = test::ref_init(c, p, in.cube, in.traj);
    rrefined = test::ref_refine(c, p, in.sensing, rinit);
  }
  EXPECT_EQ(init.sizes(), (std::vector<std::int64_t>{1, 6, 21, 3}));
  EXPECT_EQ(refined.sizes(), (std::vector<std::int64_t>{1, 6, 21, 3}));
  EXPECT_LT((init - rinit).abs().max().item<double>(), 1e-4);
  EXPECT_LT((refined - rrefined).abs().max().item<double>(), 1e-4);
  EXPECT_TRUE(torch::equal(refined.select(2, 0), init.select(2, 0)));  // the wrist stays
}

TEST(GearsModel, AblationsRunWithTheRightShapes) {
  torch::manual_seed(6);
  for (const char* which : {"r0", "no_disp", "fc"}) {
    ModelConfig c = test::tiny_config();
    if (std::string(which) == "r0") c.local.radius = 0.0;
    if (std::string(which) == "no_disp") c.displacement.enabled = false;
    if (std::string(which) == "fc") c.displacement.mixer = "fc";
    GearsModel model(c);
    model->eval();
    Inputs in = random_inputs(c, 2, 4);
    if (!c.use_local_features()) in.sensing.points = torch::Tensor();  // no sensor needed
    const test::Params p = model->named_parameters();
    torch::NoGradGuard guard;
    const torch::Tensor init = model->init_forward(in.cube, in.traj);
    const torch::Tensor refined = model->refine_forward(in.sensing, init);
    EXPECT_EQ(refined.sizes(), init.sizes()) << which;
    if (!c.displacement.enabled) {
      EXPECT_TRUE(torch::equal(refined, init)) << which;
      EXPECT_FALSE(p.contains("displacement.head.weight"));
    } else {
      EXPECT_LT((refined - test::ref_refine(c, p, in.sensing, init)).abs().max().item<double>(),
                1e-4)
          << which;
    }
    if (!c.use_local_features()) {
      EXPECT_FALSE(p.contains("local_net.out.weight"));
    }
  }
}

TEST(GearsModel, FrameContextFeedsTheFramesInputsToTheRefinement) {
  torch::manual_seed(8);
  ModelConfig c = test::tiny_config();
  c.displacement.frame_context = true;
  GearsModel model(c);
  model->eval();
  Inputs in = random_inputs(c, 2, 4);
  torch::NoGradGuard guard;
  const torch::Tensor init = model->init_forward(in.cube, in.traj);
  // Without the frames' inputs in the sensing it says what is missing.
  try {
    model->refine_forward(in.sensing, init);
    ADD_FAILURE() << "no error without the cube in the sensing";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_context"), std::string::npos) << e.what();
  }
  in.sensing.cube = in.cube;
  in.sensing.trajectory = in.traj;
  const torch::Tensor refined = model->refine_forward(in.sensing, init);
  // Same joints and local points, another trajectory in frame 2 of window 0: only that frame's
  // tokens change before the attention, so the refinement changes.
  LocalSensing other = in.sensing;
  other.trajectory = in.traj.clone();
  other.trajectory[0][2] += 1.0;
  const torch::Tensor moved = model->refine_forward(other, init);
  EXPECT_GT((moved - refined).abs().max().item<double>(), 1e-5);
  EXPECT_TRUE(torch::equal(moved[1], refined[1]));  // window 1 is untouched
  EXPECT_TRUE(model->named_parameters().contains("frame_context.weight"));
}

TEST(GearsModel, RaySensorReadingsReachTheRefinement) {
  torch::manual_seed(10);
  ModelConfig c = test::tiny_config();
  c.rays.directions = 6;
  GearsModel model(c);
  Inputs in = random_inputs(c, 2, 4);
  const torch::Tensor init = model->init_forward(in.cube, in.traj).detach();
  // Without the readings it says what is missing.
  try {
    model->refine_forward(in.sensing, init);
    ADD_FAILURE() << "no error without the ray readings";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("ray readings"), std::string::npos) << e.what();
  }
  in.sensing.rays = torch::rand({2, 4, 21, 6});
  const torch::Tensor refined = model->refine_forward(in.sensing, init);
  LocalSensing other = in.sensing;
  other.rays = in.sensing.rays.clone();
  other.rays[1][3][8] = 1.0;  // window 1, frame 3, one joint: nothing in range any more
  {
    torch::NoGradGuard guard;
    const torch::Tensor moved = model->refine_forward(other, init);
    EXPECT_GT((moved[1] - refined[1]).abs().max().item<double>(), 1e-6);
    EXPECT_TRUE(torch::equal(moved[0], refined.detach()[0]));  // window 0 is untouched
  }
  refined.pow(2).sum().backward();
  const auto params = model->named_parameters();
  ASSERT_TRUE(params.contains("ray_net.0.weight"));
  EXPECT_GT(params["ray_net.0.weight"].grad().abs().sum().item<double>(), 0.0);
}

TEST(GearsModel, FrameContextTrainsOnlyTheDisplacementSide) {
  torch::manual_seed(9);
  ModelConfig c = test::tiny_config();
  c.displacement.frame_context = true;
  GearsModel model(c);
  Inputs in = random_inputs(c, 1, 4);
  in.sensing.cube = in.cube;
  in.sensing.trajectory = in.traj;
  const torch::Tensor init = model->init_forward(in.cube, in.traj).detach();
  model->refine_forward(in.sensing, init).pow(2).sum().backward();
  for (const auto& kv : model->named_parameters()) {
    const bool has_grad =
        kv.value().grad().defined() && kv.value().grad().abs().sum().item<double>() > 0;
    if (kv.key().rfind("joint_init.", 0) == 0) {
      EXPECT_FALSE(has_grad) << kv.key();
    } else if (kv.key() == "frame_context.weight") {
      EXPECT_TRUE(has_grad) << kv.key();
    }
  }
}

TEST(GearsModel, InitJointsAreDetachedBeforeRefinement) {
  torch::manual_seed(7);
  const ModelConfig c = test::tiny_config();
  GearsModel model(c);
  const Inputs in = random_inputs(c, 1, 4);
  GearsOutput out = model->forward(in.cube, in.traj, [&](const torch::Tensor& j) {
    EXPECT_FALSE(j.requires_grad());
    return in.sensing;
  });
  out.init = out.init.detach();  // keep L_disp only
  const torch::Tensor loss = (out.refined - in.gt).pow(2).mean();
  loss.backward();
  for (const auto& kv : model->named_parameters()) {
    const bool init_net = kv.key().rfind("joint_init.", 0) == 0;
    const bool has_grad =
        kv.value().grad().defined() && kv.value().grad().abs().sum().item<double>() > 0;
    EXPECT_EQ(has_grad, !init_net) << kv.key();
  }
}

TEST(GearsModel, TinyModelOverfitsTinyProblem) {
  torch::manual_seed(8);
  const ModelConfig c = test::tiny_config();
  GearsModel model(c);
  model->train();
  const Inputs in = random_inputs(c, 2, 6);
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(1e-2));
  double first = 0, last = 0, last_disp = 0, first_disp = 0;
  for (int step = 0; step < 150; ++step) {
    opt.zero_grad();
    const GearsOutput out =
        model->forward(in.cube, in.traj, [&](const torch::Tensor&) { return in.sensing; });
    const GearsLoss l = model->loss(out, in.gt);
    l.total.backward();
    opt.step();
    if (step == 0) {
      first = l.total.item<double>();
      first_disp = l.disp.item<double>();
    }
    last = l.total.item<double>();
    last_disp = l.disp.item<double>();
  }
  EXPECT_LT(last, first / 10) << first << " → " << last;
  EXPECT_LT(last_disp, first_disp / 10) << first_disp << " → " << last_disp;
}

TEST(GearsModel, DistanceLossIsTheMeanJointDistanceInCentimetres) {
  torch::manual_seed(3);
  ModelConfig c = test::tiny_config();
  GearsModel model(c);
  const Inputs in = random_inputs(c, 1, 4);
  GearsOutput out =
      model->forward(in.cube, in.traj, [&](const torch::Tensor&) { return in.sensing; });
  // Refined joints 3 mm off along x and 4 mm along y: 5 mm = 0.5 cm for every non-wrist joint.
  out.refined = in.gt.clone();
  out.refined.narrow(3, 0, 1) += 0.003;
  out.refined.narrow(3, 1, 1) += 0.004;
  out.refined.narrow(2, 0, 1).copy_(in.gt.narrow(2, 0, 1) + 1.0);  // the wrist is not counted
  const GearsLoss squared = model->loss(out, in.gt);
  EXPECT_NEAR(squared.disp.item<double>(), (0.3 * 0.3 + 0.4 * 0.4) / 3, 1e-5);  // Eq. 12, cm²
  c.train.disp_loss = "distance";
  GearsModel distance_model(c);
  const GearsLoss distance = distance_model->loss(out, in.gt);
  EXPECT_NEAR(distance.disp.item<double>(), 0.5, 1e-4);
  EXPECT_NEAR(distance.init.item<double>(), squared.init.item<double>(), 1e-6);  // L_init: Eq. 2
}

TEST(GearsModel, BadInputShapesAreRejected) {
  const ModelConfig c = test::tiny_config();
  GearsModel model(c);
  Inputs in = random_inputs(c, 1, 3);
  EXPECT_THROW(model->init_forward(in.cube.narrow(3, 0, 3), in.traj), c10::Error);
  EXPECT_THROW(model->init_forward(in.cube, in.traj.narrow(2, 0, 10)), c10::Error);
  const torch::Tensor init = torch::zeros({1, 3, 21, 3});
  LocalSensing bad = in.sensing;
  bad.rotations = torch::eye(3).expand({1, 3, 20, 3, 3});
  EXPECT_THROW(model->refine_forward(bad, init), c10::Error);
  EXPECT_THROW(parse_device("tpu"), Error);
}
