/// @file
/// @brief The trainer learns a tiny problem, resumes bit-identically, and writes its run folder.
#include "gears/train/trainer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "gears/core/paths.hpp"
#include "gears/core/rotation.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/pose_hand.hpp"
#include "nn/reference.hpp"

using namespace gears;
namespace fs = std::filesystem;

namespace {

/// The nn tests' tiny model, set up to train in seconds.
ModelConfig tiny_config() {
  ModelConfig c = test::tiny_config();
  c.cube.surface_samples = 2000;
  c.local.surface_samples = 500;
  c.displacement.blocks = 1;
  c.train.window = 10;
  c.train.stride = 10;
  c.train.batch = 4;
  c.train.lr = 5e-3;
  c.train.lr_min = 5e-3;
  c.train.t0_epochs = 1000;
  return c;
}

/// Sequences of a wrist approaching spheres of different sizes; the ground-truth hand in the
/// wrist frame is the rest skeleton, opened wider for larger spheres: learnable from the cube.
TrainingSet tiny_set(const ModelConfig& c, const Points& rest, int n_sequences) {
  TrainingSet set;
  for (int s = 0; s < n_sequences; ++s) {
    const float radius = 0.02f + 0.01f * s;
    const TriangleMesh mesh = icosphere(radius, 2);
    Sequence seq;
    const int T = 20;
    seq.fps = 30;
    seq.obj_mesh = "sphere.obj";
    seq.obj_transl = Points::Zero(T, 3);
    seq.obj_orient = Points::Zero(T, 3);
    seq.wrist_pos.resize(T, 3);
    seq.wrist_orient.resize(T, 3);
    seq.joints.resize(T, 63);
    for (int t = 0; t < T; ++t) {
      // Palm (−y) towards the sphere at the origin, fingers (−x) across it.
      const RigidTransform wrist{axis_angle_to_matrix(Vec3d(0, 0, 0.1 * s)),
                                 Vec3d(0.06, radius + 0.03 + 0.004 * (T - t), 0.0)};
      seq.wrist_pos.row(t) = wrist.t.cast<float>().transpose();
      seq.wrist_orient.row(t) = matrix_to_axis_angle(wrist.R).cast<float>().transpose();
      for (int k = 0; k < 21; ++k) {
        const Vec3d local = rest.row(k).transpose().cast<double>() * (0.8 + 5.0 * radius);
        seq.joints.block<1, 3>(t, 3 * k) = wrist.apply(local).cast<float>().transpose();
      }
    }
    set.add(seq, "seq" + std::to_string(s), "sphere" + std::to_string(s), mesh, c);
  }
  return set;
}

Points open_hand_rest() {
  const HandModel hand = HandModel::load(asset_path("hands/open_right.npz"));
  return rest_skeleton(hand, Eigen::VectorXf::Zero(hand.num_betas()));
}

torch::Tensor to_tensor(const Points& p) {
  return torch::from_blob(const_cast<float*>(p.data()), {21, 3}).clone();
}

std::string temp_run(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gears_trainer_test_" + name);
  fs::remove_all(dir);
  return dir.string();
}

}  // namespace

TEST(Trainer, OverfitsATinyProblem) {
  const ModelConfig c = tiny_config();
  const Points rest = open_hand_rest();
  TrainOptions o;
  o.run_dir = temp_run("overfit");
  o.epochs = 40;
  o.threads = 2;
  Trainer trainer(c, tiny_set(c, rest, 4), tiny_set(c, rest, 1), to_tensor(rest), o);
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
  ModelConfig c = tiny_config();
  c.joint_init.dropout = 0.1;  // the dropout stream must resume too
  c.displacement.dropout = 0.1;
  const Points rest = open_hand_rest();
  auto params_after = [&](const std::string& run, int epochs, bool resume) {
    TrainOptions o;
    o.run_dir = run;
    o.epochs = epochs;
    o.resume = resume;
    o.threads = 2;
    Trainer t(c, tiny_set(c, rest, 3), tiny_set(c, rest, 1), to_tensor(rest), o);
    t.run();
    return torch::cat([&] {
      std::vector<torch::Tensor> flat;
      for (const auto& p : t.model()->parameters()) flat.push_back(p.detach().reshape(-1).clone());
      return flat;
    }());
  };
  const std::string straight = temp_run("straight"), split = temp_run("split");
  const torch::Tensor a = params_after(straight, 4, false);
  params_after(split, 2, false);
  const torch::Tensor b = params_after(split, 4, true);
  EXPECT_TRUE(torch::equal(a, b)) << "max difference " << (a - b).abs().max().item<float>();
  fs::remove_all(straight);
  fs::remove_all(split);
}
