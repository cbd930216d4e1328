/// @file
/// @brief The trainer learns a tiny problem, resumes bit-identically, and writes its run folder.
#include "gears/train/trainer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include <cmath>

#include "train/train_test_util.hpp"

using namespace gears;
namespace fs = std::filesystem;

TEST(Trainer, OverfitsATinyProblem) {
  const ModelConfig c = test::tiny_train_config();
  const Points rest = test::open_hand_rest();
  TrainOptions o;
  o.run_dir = test::temp_run("overfit");
  o.epochs = 40;
  o.threads = 2;
  Trainer trainer(c, test::tiny_set(c, rest, 4), test::tiny_set(c, rest, 1), test::to_tensor(rest),
                  o);
  const std::vector<EpochRecord> log = trainer.run();
  ASSERT_EQ(log.size(), 40u);
  const double first = log.front().train_mpjpe, last = log.back().train_mpjpe;
  EXPECT_LT(last, first / 10) << "MPJPE " << 1e3 * first << " mm → " << 1e3 * last << " mm";
  EXPECT_LT(log.back().val_mpjpe, log.front().val_mpjpe);
  for (const char* f : {"last.ckpt", "best.ckpt", "log.csv", "loss.svg", "state.pt"})
    EXPECT_TRUE(fs::exists(fs::path(o.run_dir) / f)) << f;
  fs::remove_all(o.run_dir);
}

TEST(Trainer, ResumeContinuesBitIdentically) {
  ModelConfig c = test::tiny_train_config();
  c.joint_init.dropout = 0.1;  // the dropout stream must resume too
  c.displacement.dropout = 0.1;
  const Points rest = test::open_hand_rest();
  auto params_after = [&](const std::string& run, int epochs, bool resume) {
    TrainOptions o;
    o.run_dir = run;
    o.epochs = epochs;
    o.resume = resume;
    o.threads = 2;
    Trainer t(c, test::tiny_set(c, rest, 3), test::tiny_set(c, rest, 1), test::to_tensor(rest), o);
    t.run();
    return torch::cat([&] {
      std::vector<torch::Tensor> flat;
      for (const auto& p : t.model()->parameters()) flat.push_back(p.detach().reshape(-1).clone());
      return flat;
    }());
  };
  const std::string straight = test::temp_run("straight"), split = test::temp_run("split");
  const torch::Tensor a = params_after(straight, 4, false);
  params_after(split, 2, false);
  const torch::Tensor b = params_after(split, 4, true);
  EXPECT_TRUE(torch::equal(a, b)) << "max difference " << (a - b).abs().max().item<float>();
  fs::remove_all(straight);
  fs::remove_all(split);
}

// Clips that give their hand's shape (hand_betas): the JointInitNet's target is the same pose
// on the mean hand, and training runs on the shaped hands (IK on their own skeletons).
TEST(TrainingSet, AKnownShapeGivesTheMeanHandTarget) {
  const ModelConfig c = test::tiny_train_config();
  const HandModel hand = HandModel::load(asset_path("hands/open_right.npz"));
  const Points mean_rest = test::open_hand_rest();
  HandPose pose;
  pose.betas = Eigen::VectorXf::Zero(hand.num_betas());
  pose.theta.row(0) << 0.3f, -0.2f, 0.1f;
  for (int k = 1; k < 16; ++k) pose.theta.row(k) << 0.0f, 0.0f, 0.25f;  // flexed
  HandPose shaped = pose;
  shaped.betas = Eigen::VectorXf::Constant(hand.num_betas(), -0.8f);
  shaped.betas[0] = 2.0f;  // a large hand
  const Points mean_joints = pose_hand(hand, pose).joints;
  const Points joints = pose_hand(hand, shaped).joints;

  Sequence seq;
  const int T = 12;
  seq.fps = 30;
  seq.obj_mesh = "sphere.obj";
  seq.obj_transl = Points::Zero(T, 3);
  seq.obj_orient = Points::Zero(T, 3);
  seq.wrist_pos = joints.row(0).replicate(T, 1);
  seq.wrist_orient = pose.theta.row(0).replicate(T, 1);
  seq.joints = Eigen::Map<const Eigen::RowVectorXf>(joints.data(), 63).replicate(T, 1);
  seq.hand_betas = shaped.betas;
  TrainingSet set;
  set.add(seq, "shaped", "sphere", icosphere(0.04f, 2), c, &hand);
  const TrainingSequence& s = set.sequences.at(0);
  ASSERT_EQ(s.rest.rows(), 21);
  ASSERT_EQ(s.mean_hand_joints.rows(), T);
  const Points target = Eigen::Map<const Points>(s.mean_hand_joints.row(T - 1).data(), 21, 3);
  // The target is the mean hand's pose put on the clip's wrist.
  for (int k = 1; k < 21; ++k) {
    const Eigen::RowVector3f want = mean_joints.row(k) - mean_joints.row(0) + joints.row(0);
    EXPECT_LT((target.row(k) - want).norm(), k >= 16 ? 2e-3f : 2e-4f) << "joint " << k;
  }
  EXPECT_GT((target - joints).rowwise().norm().maxCoeff(), 5e-3f);
  // Without the hand the shape is unknown: the clip trains on its own joints.
  TrainingSet plain;
  plain.add(seq, "shaped", "sphere", icosphere(0.04f, 2), c);
  EXPECT_EQ(plain.sequences.at(0).rest.rows(), 0);

  // A short run on shaped clips goes through retargeting and the shaped IK.
  TrainOptions o;
  o.run_dir = test::temp_run("shaped");
  o.epochs = 1;
  o.threads = 1;
  Trainer trainer(c, set, TrainingSet{}, test::to_tensor(mean_rest), o);
  const std::vector<EpochRecord> log = trainer.run();
  ASSERT_EQ(log.size(), 1u);
  EXPECT_TRUE(std::isfinite(log.front().train_mpjpe));
  fs::remove_all(o.run_dir);
}
