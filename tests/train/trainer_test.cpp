/// @file
/// @brief The trainer learns a tiny problem, resumes bit-identically, and writes its run folder.
#include "gears/train/trainer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include <cmath>

#include "gears/core/error.hpp"
#include "gears/nn/checkpoint.hpp"
#include "train/train_test_util.hpp"

using namespace gears;
namespace fs = std::filesystem;

TEST(Trainer, OverfitsATinyProblem) {
  const ModelConfig c = test::tiny_train_config();
  const Points rest = test::open_hand_rest();
  const TrainOptions o = test::tiny_options("overfit", 40, 2);
  Trainer trainer(c, test::tiny_set(c, rest, 4), test::tiny_set(c, rest, 1), test::to_tensor(rest),
                  o);
  const std::vector<EpochRecord> log = trainer.run();
  ASSERT_EQ(log.size(), 40u);
  const double first = log.front().train_mpjpe, last = log.back().train_mpjpe;
  EXPECT_LT(last, first / 10) << "MPJPE " << 1e3 * first << " mm → " << 1e3 * last << " mm";
  EXPECT_LT(log.back().val_mpjpe, log.front().val_mpjpe);
  for (const char* f : {"last.ckpt", "best.ckpt", "log.csv", "loss.svg", "state.pt"})
    EXPECT_TRUE(fs::exists(fs::path(o.run_dir) / f)) << f;
  // The last checkpoint's meta records the last epoch's errors (mm).
  const nlohmann::json meta = load_checkpoint(o.run_dir + "/last.ckpt").meta;
  EXPECT_NEAR(meta["train_mpjpe_mm"].get<double>(), 1e3 * last, 1e-6);
  EXPECT_NEAR(meta["val_mpjpe_mm"].get<double>(), 1e3 * log.back().val_mpjpe, 1e-6);
  fs::remove_all(o.run_dir);
}

TEST(Trainer, ResumeContinuesBitIdentically) {
  ModelConfig c = test::tiny_train_config();
  c.joint_init.dropout = 0.1;  // the dropout stream must resume too
  c.displacement.dropout = 0.1;
  c.train.init_bend = 0.2;  // and the finger bends drawn for the displacement net's input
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

// Without the displacement stage (`gears train --init-only`, a fold model) the JointInitNet
// still learns, and the refined joints are its own.
TEST(Trainer, InitOnlyTrainsTheJointInitNetAlone) {
  ModelConfig c = test::tiny_train_config();
  c.displacement.enabled = false;
  const Points rest = test::open_hand_rest();
  TrainOptions o;
  o.run_dir = test::temp_run("init_only");
  o.epochs = 10;
  o.threads = 1;
  Trainer t(c, test::tiny_set(c, rest, 4), test::tiny_set(c, rest, 1), test::to_tensor(rest), o);
  const std::vector<EpochRecord> log = t.run();
  ASSERT_EQ(log.size(), 10u);
  EXPECT_LT(log.back().train_init_mpjpe, log.front().train_init_mpjpe / 2);
  for (const EpochRecord& r : log) {
    EXPECT_EQ(r.train_mpjpe, r.train_init_mpjpe) << "epoch " << r.epoch;
    EXPECT_EQ(r.val_mpjpe, r.val_init_mpjpe) << "epoch " << r.epoch;
  }
  fs::remove_all(o.run_dir);
}

TEST(TrainingSet, ObjectFoldsAreStableAndHoldOutRemovesOneFold) {
  // A mirrored copy shares its object's fold; the folds split many names roughly evenly.
  EXPECT_EQ(object_fold("mug-00008", 3), object_fold("mug-00008#mirrored", 3));
  int in_zero = 0;
  for (int i = 0; i < 200; ++i) {
    const int f = object_fold("box-" + std::to_string(i), 2);
    ASSERT_TRUE(f == 0 || f == 1);
    in_zero += f == 0;
  }
  EXPECT_GT(in_zero, 60);
  EXPECT_LT(in_zero, 140);

  const ModelConfig c = test::tiny_train_config();
  TrainingSet set = test::tiny_set(c, test::open_hand_rest(), 6);
  int in_fold1 = 0;
  for (const TrainingSequence& s : set.sequences) in_fold1 += object_fold(s.object, 2) == 1;
  set.hold_out_fold(1, 2);
  EXPECT_EQ(set.sequences.size(), 6u - in_fold1);
  for (const TrainingSequence& s : set.sequences) EXPECT_EQ(object_fold(s.object, 2), 0);
  EXPECT_EQ(set.surfaces.size(), set.sequences.size());  // one object per tiny sequence
  EXPECT_THROW(set.hold_out_fold(2, 2), Error);
}

// With held-out initial joints the displacement stage learns to correct that model's errors,
// and the JointInitNet trains exactly as without them (its loss never sees them).
TEST(Trainer, DisplacementLearnsFromHeldOutInitialJoints) {
  const ModelConfig c = test::tiny_train_config();
  const Points rest = test::open_hand_rest();
  auto train = [&](const std::string& run, std::vector<std::string> heldout) {
    TrainOptions o;
    o.run_dir = run;
    o.epochs = 20;
    o.threads = 1;
    o.heldout_init = std::move(heldout);
    Trainer t(c, test::tiny_set(c, rest, 4), TrainingSet{}, test::to_tensor(rest), o);
    return t.run();
  };
  const std::string plain_run = test::temp_run("plain");
  const std::vector<EpochRecord> plain = train(plain_run, {});
  // A "fold model" whose joints are all 3.5 cm off: the trained JointInitNet with its output
  // bias shifted.
  Checkpoint fold = load_checkpoint((fs::path(plain_run) / "best.ckpt").string());
  {
    torch::NoGradGuard no_grad;
    int shifted = 0;
    for (auto& p : fold.model->named_parameters())
      if (p.key().find("joint_init") == 0 && p.key().find("bias") != std::string::npos &&
          p.value().numel() == 60) {
        p.value().add_(0.2);  // network units of 0.1 m, on every coordinate
        ++shifted;
      }
    ASSERT_EQ(shifted, 1) << "the JointInitNet's output layer was not found";
  }
  const std::string path = plain_run + "_fold.ckpt";
  save_checkpoint(path, fold.model, c);

  const std::string stacked_run = test::temp_run("stacked");
  const std::vector<EpochRecord> stacked = train(stacked_run, {path, path});
  ASSERT_EQ(stacked.size(), 20u);
  // The displacement stage starts from the fold model's joints …
  EXPECT_GT(stacked.front().train_mpjpe, 0.025);
  // … and learns to undo most of their error.
  EXPECT_LT(stacked.back().train_mpjpe, 0.4 * stacked.front().train_mpjpe)
      << 1e3 * stacked.front().train_mpjpe << " mm → " << 1e3 * stacked.back().train_mpjpe << " mm";
  for (size_t e = 0; e < plain.size(); ++e)
    EXPECT_NEAR(stacked[e].train_init_mpjpe, plain[e].train_init_mpjpe, 1e-7) << "epoch " << e;
  // One checkpoint is not a set of folds.
  TrainOptions bad;
  bad.run_dir = test::temp_run("bad");
  bad.heldout_init = {path};
  EXPECT_THROW(Trainer(c, test::tiny_set(c, rest, 2), TrainingSet{}, test::to_tensor(rest), bad),
               Error);
  for (const std::string& p : {plain_run, stacked_run, bad.run_dir, path}) fs::remove_all(p);
}

// train.refine_passes 2: the displacement stage unrolled twice, each pass on the previous
// one's joints. The JointInitNet trains exactly as with one pass (L_init is the same in every
// pass), the refined joints learn, and validation refines twice, as inference does.
TEST(Trainer, UnrolledRefinementPassesLeaveTheJointInitNetAndLearn) {
  const Points rest = test::open_hand_rest();
  auto train = [&](const std::string& run, int passes) {
    ModelConfig c = test::tiny_train_config();
    c.train.refine_passes = passes;
    c.inference.refine_iterations = passes;
    TrainOptions o;
    o.run_dir = run;
    o.epochs = 12;
    o.threads = 1;
    Trainer t(c, test::tiny_set(c, rest, 4), test::tiny_set(c, rest, 1), test::to_tensor(rest), o);
    return t.run();
  };
  const std::string one_run = test::temp_run("one_pass"), two_run = test::temp_run("two_passes");
  const std::vector<EpochRecord> one = train(one_run, 1), two = train(two_run, 2);
  ASSERT_EQ(two.size(), one.size());
  bool refined_differs = false;
  for (size_t e = 0; e < one.size(); ++e) {
    EXPECT_NEAR(two[e].train_init_mpjpe, one[e].train_init_mpjpe, 1e-7) << "epoch " << e;
    EXPECT_NEAR(two[e].val_init_mpjpe, one[e].val_init_mpjpe, 1e-7) << "epoch " << e;
    refined_differs = refined_differs || std::abs(two[e].train_mpjpe - one[e].train_mpjpe) > 1e-6;
  }
  EXPECT_TRUE(refined_differs) << "the second pass changed nothing";
  EXPECT_LT(two.back().train_mpjpe, two.front().train_mpjpe / 5)
      << 1e3 * two.front().train_mpjpe << " mm → " << 1e3 * two.back().train_mpjpe << " mm";
  EXPECT_LT(two.back().val_mpjpe, two.front().val_mpjpe);
  for (const std::string& p : {one_run, two_run}) fs::remove_all(p);
}

TEST(Trainer, FineTuningStartsFromACheckpointAndCanFreezeTheJointInitNet) {
  // A run trained a little; a second run starts from its last checkpoint with the JointInitNet
  // frozen: its first weights are the checkpoint's, the JointInitNet's never change (its
  // validation error is the same every epoch) and the displacement stage still learns.
  const Points rest = test::open_hand_rest();
  ModelConfig c = test::tiny_train_config();
  const TrainOptions o = test::tiny_options("finetune_base", 3);
  {
    Trainer base(c, test::tiny_set(c, rest, 4), test::tiny_set(c, rest, 1), test::to_tensor(rest),
                 o);
    base.run();
  }
  const std::string ckpt = o.run_dir + "/last.ckpt";
  const Checkpoint start = load_checkpoint(ckpt);
  TrainOptions f = test::tiny_options("finetune", 8);
  f.init_from = ckpt;
  f.freeze_init = true;
  Trainer t(c, test::tiny_set(c, rest, 4), test::tiny_set(c, rest, 1), test::to_tensor(rest), f);
  const auto theirs = start.model->named_parameters();
  for (const auto& p : t.model()->named_parameters())
    ASSERT_TRUE(torch::equal(p.value(), theirs[p.key()])) << p.key();
  const std::vector<EpochRecord> log = t.run();
  for (const auto& p : t.model()->named_parameters()) {
    const bool joint_init = p.key().rfind("joint_init.", 0) == 0;
    EXPECT_EQ(torch::equal(p.value(), theirs[p.key()]), joint_init) << p.key();
  }
  for (const EpochRecord& r : log) EXPECT_EQ(r.val_init_mpjpe, log.front().val_init_mpjpe);
  EXPECT_LT(log.back().train_mpjpe, log.front().train_mpjpe);
  EXPECT_EQ(load_checkpoint(f.run_dir + "/last.ckpt").meta["init_from"], ckpt);

  // Another architecture is refused, naming the key.
  ModelConfig other = c;
  other.displacement.heads = 1;
  EXPECT_THROW(Trainer(other, test::tiny_set(other, rest, 2), test::tiny_set(other, rest, 1),
                       test::to_tensor(rest), f),
               Error);
  for (const std::string& p : {o.run_dir, f.run_dir}) fs::remove_all(p);
}
