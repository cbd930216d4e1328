/// @file
/// @brief The speed benchmarks' scene.
#include "gears/synth/bench_scene.hpp"

#include <algorithm>
#include <cmath>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/object_mesh.hpp"

namespace gears {

const TriangleMesh& bench_mug() {
  static const TriangleMesh mug = make_procedural_object(ObjectKind::kMug, 0.10, 1).mesh;
  return mug;
}

Sequence mug_reach_and_carry(int frames) {
  GEARS_CHECK(frames >= 2, "mug_reach_and_carry: needs at least 2 frames, got ", frames);
  Sequence s;
  s.fps = 30;
  s.obj_mesh = "mug";
  s.obj_transl.resize(frames, 3);
  s.obj_orient.resize(frames, 3);
  s.wrist_pos.resize(frames, 3);
  s.wrist_orient.resize(frames, 3);
  // The wrist in the mug's frame once the hand is on it: palm down, beside the mug's axis.
  const RigidTransform grasp{axis_angle_to_matrix(Vec3d(M_PI / 2, 0, 0)), Vec3d(0.02, 0, 0.12)};
  const double half = frames / 2.0;
  for (int t = 0; t < frames; ++t) {
    const double reach = std::max(0.0, 1.0 - t / half), carry = std::max(0.0, (t - half) / half);
    const RigidTransform object{axis_angle_to_matrix(Vec3d(0, 0, 0.8 * carry)),
                                Vec3d(0, 0, 0.15 * carry)};
    RigidTransform wrist = object * grasp;
    wrist.t += Vec3d(0, 0, 0.2 * reach);
    s.obj_transl.row(t) = object.t.cast<float>().transpose();
    s.obj_orient.row(t) = matrix_to_axis_angle(object.R).cast<float>().transpose();
    s.wrist_pos.row(t) = wrist.t.cast<float>().transpose();
    s.wrist_orient.row(t) = matrix_to_axis_angle(wrist.R).cast<float>().transpose();
  }
  return s;
}

}  // namespace gears
