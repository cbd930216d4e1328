/// @file
/// @brief What the synthesis tests share: a tiny untrained model and a simple task.
#pragma once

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

}  // namespace gears::test
