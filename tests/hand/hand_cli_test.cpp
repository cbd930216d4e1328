/// @file
/// @brief `gears hand fit` and `gears hand pose` end to end on the fixture hand.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "gears/core/joint_metrics.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/npz.hpp"
#include "io/io_test_util.hpp"
#include "test_hand.hpp"

namespace gears {
namespace {

TEST(HandCli, FitThenPose) {
  if (!std::filesystem::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const test::ScratchDir dir;
  const auto run = [&](const std::string& args) { return test::run_gears_cli(dir, args).code; };
  const HandModel m = test::make_test_hand();
  const std::string hand = test::temp_path("cli_hand.npz");
  m.save(hand);
  // 20 frames of a moving hand.
  const int T = 20;
  std::mt19937 rng(1);
  std::normal_distribution<float> n(0.0f, 0.3f);
  HandTheta a;
  for (int i = 0; i < a.size(); ++i) a.data()[i] = n(rng);
  MatrixXfR joints(T, 63);
  for (int t = 0; t < T; ++t) {
    HandPose p;
    p.theta = a * (0.5f + 0.02f * t);
    p.transl = Vec3(0.01f * t, 0, 0);
    const PosedHand h = pose_hand(m, p);
    joints.row(t) = Eigen::Map<const Eigen::RowVectorXf>(h.joints.data(), 63);
  }
  Npz in;
  in.set("joints", joints, {T, 21, 3});
  in.set_scalar("fps", 30.0);
  const std::string jp = test::temp_path("cli_joints.npz"), pp = test::temp_path("cli_params.npz");
  in.save(jp);
  ASSERT_EQ(run("hand fit " + jp + " -o " + pp + " --hand " + hand), 0);
  const Npz params = Npz::load(pp);
  EXPECT_EQ(params.shape("hand_pose"), (std::vector<int64_t>{T, 45}));
  EXPECT_EQ(params.shape("hand_orient"), (std::vector<int64_t>{T, 3}));
  EXPECT_EQ(params.shape("hand_transl"), (std::vector<int64_t>{T, 3}));
  EXPECT_EQ(params.shape("hand_betas"), (std::vector<int64_t>{2}));
  EXPECT_EQ(params.shape("joints"), (std::vector<int64_t>{T, 21, 3}));
  EXPECT_TRUE(params.has("fps"));  // input keys are kept

  const std::string out = test::temp_path("cli_posed.npz");
  ASSERT_EQ(run("hand pose " + pp + " -o " + out + " --hand " + hand), 0);
  const Npz posed = Npz::load(out);
  EXPECT_EQ(posed.shape("verts"), (std::vector<int64_t>{T, m.num_verts(), 3}));
  const MatrixXfR pj = posed.matrix("joints", T, 63);
  EXPECT_LT((pj - params.matrix("joints", T, 63)).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT(mpjpe(pj, joints), 3e-3);  // the fit follows the input (smoothed, within limits)

  const std::string obj = test::temp_path("cli_posed.obj");
  ASSERT_EQ(run("hand pose " + pp + " -o " + obj + " --frame 7 --hand " + hand), 0);
  std::ifstream f(obj);
  int nv = 0;
  for (std::string line; std::getline(f, line);) nv += line.rfind("v ", 0) == 0;
  EXPECT_EQ(nv, m.num_verts());
  EXPECT_EQ(run("hand pose " + pp + " -o " + obj + " --frame 99 --hand " + hand), 2);
  EXPECT_EQ(run("hand pose " + pp + " -o " + test::temp_path("x.txt") + " --hand " + hand), 2);
}

}  // namespace
}  // namespace gears
