/// @file
/// @brief What the trainer tests share: the nn tests' tiny model set up to train in seconds and
/// a tiny learnable training set.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "gears/core/paths.hpp"
#include "gears/core/rotation.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/train/trainer.hpp"
#include "nn/reference.hpp"

namespace gears::test {

/// The nn tests' tiny model, set up to train in seconds.
inline ModelConfig tiny_train_config() {
  ModelConfig c = tiny_config();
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
inline TrainingSet tiny_set(const ModelConfig& c, const Points& rest, int n_sequences) {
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

inline Points open_hand_rest() {
  const HandModel hand = HandModel::load(asset_path("hands/open_right.npz"));
  return rest_skeleton(hand, Eigen::VectorXf::Zero(hand.num_betas()));
}

inline torch::Tensor to_tensor(const Points& p) {
  return torch::from_blob(const_cast<float*>(p.data()), {21, 3}).clone();
}

/// A fresh run folder of this process (two test runs on one machine must not share it).
inline std::string temp_run(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("gears_trainer_test_" + name + "." + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

/// Options of a tiny run: a fresh folder temp_run(name), `epochs` epochs on `threads` threads.
inline TrainOptions tiny_options(const std::string& name, int epochs, int threads = 1) {
  TrainOptions o;
  o.run_dir = temp_run(name);
  o.epochs = epochs;
  o.threads = threads;
  return o;
}

}  // namespace gears::test
