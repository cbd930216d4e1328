/// @file
/// @brief What the synthesis tests share: a tiny untrained model and a simple task.
#pragma once

#include "gears/core/rotation.hpp"
#include "gears/synth/synthesize.hpp"
#include "nn/reference.hpp"

namespace gears::test {

inline Checkpoint tiny_model() {
  ModelConfig c = test::tiny_config();
  c.cube.surface_samples = 2000;
  c.local.surface_samples = 500;
  c.displacement.blocks = 1;
  c.train.window = 10;
  torch::manual_seed(3);
  Checkpoint ck;
  ck.config = c;
  ck.model = GearsModel(c);
  ck.model->eval();
  return ck;
}

/// A wrist passing over a 4 cm sphere that moves slowly along y.
inline Sequence task(int T) {
  Sequence s;
  s.fps = 30;
  s.obj_mesh = "sphere";
  s.obj_transl.resize(T, 3);
  s.obj_orient = Points::Zero(T, 3);
  s.wrist_pos.resize(T, 3);
  s.wrist_orient.resize(T, 3);
  for (int t = 0; t < T; ++t) {
    s.obj_transl.row(t) << 0.0f, 0.002f * t, 0.0f;
    s.wrist_pos.row(t) << 0.07f - 0.001f * t, 0.06f + 0.002f * t, 0.01f;
    s.wrist_orient.row(t) << 0.1f, 0.0f, 0.02f * t;
  }
  return s;
}

/// A frame's pose from rows of a position and an axis-angle array.
inline RigidTransform pose_at(const Points& pos, const Points& aa, int t) {
  return RigidTransform::from_axis_angle(aa.row(t).transpose().cast<double>(),
                                         pos.row(t).transpose().cast<double>());
}

/// task(T)'s reach for the first `reach` frames, then a carry: the wrist lifts and turns, and
/// the object keeps the pose in the wrist frame it had at frame reach − 1 (a held object).
inline Sequence carry_task(int T, int reach) {
  Sequence s = task(T);
  const RigidTransform held = pose_at(s.wrist_pos, s.wrist_orient, reach - 1).inverse() *
                              pose_at(s.obj_transl, s.obj_orient, reach - 1);
  for (int t = reach; t < T; ++t) {
    const float u = static_cast<float>(t - reach + 1);
    s.wrist_pos.row(t) = s.wrist_pos.row(reach - 1) + Eigen::RowVector3f(0.0f, 0.001f, 0.004f) * u;
    s.wrist_orient.row(t) =
        s.wrist_orient.row(reach - 1) + Eigen::RowVector3f(0.03f, 0.0f, 0.0f) * u;
    const RigidTransform object = pose_at(s.wrist_pos, s.wrist_orient, t) * held;
    s.obj_transl.row(t) = object.t.cast<float>().transpose();
    s.obj_orient.row(t) = matrix_to_axis_angle(object.R).cast<float>().transpose();
  }
  return s;
}

/// Joint k of frame t of `joints` (#T by 63) in that frame's wrist frame of `task`.
inline Vec3d in_wrist_frame(const Sequence& task, const MatrixXfR& joints, int t, int k) {
  return pose_at(task.wrist_pos, task.wrist_orient, t)
      .inverse()
      .apply(Vec3d(joints.block<1, 3>(t, 3 * k).transpose().cast<double>()));
}

}  // namespace gears::test
