/// @file
/// @brief Trajectory features of the JointInitNet.
#include "gears/sensors/trajectory_features.hpp"

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/core/sequence.hpp"

namespace gears {

void trajectory_features(const Trajectory& wrist, const Trajectory& object,
                         const ObjectSurface& surface, int t, const TrajectoryConfig& config,
                         float* out) {
  GEARS_CHECK(wrist.size() == object.size(), "wrist trajectory has ", wrist.size(),
              " frames but the object trajectory has ", object.size());
  GEARS_CHECK(t >= 0 && t < wrist.size(), "frame ", t, " out of range [0, ", wrist.size(), ")");
  const RigidTransform& current = wrist.poses[t];
  const Mat3d Rt_T = current.R.transpose();
  const int half = config.samples / 2;
  for (int i = -half; i <= half; ++i) {
    const double frame = t + i * config.step * wrist.fps / config.fps;
    const RigidTransform w = wrist.at_frame(frame);
    const RigidTransform o = object.at_frame(frame);
    Vec3d nearest_offset = Vec3d::Zero();
    if (surface.size() > 0) {
      const Vec3 q = (o.R.transpose() * (w.t - o.t)).cast<float>();
      const Neighbours nn = surface.index().knn(q, 1);
      GEARS_CHECK(nn.size() == 1,
                  "trajectory features: no surface point is nearest to the wrist at frame ", frame,
                  " (", w.t.transpose(), " m; is it finite and within ±", kMaxSceneCoordinate,
                  " m?)");
      const Vec3d c = o.R * surface.points().row(nn.indices[0]).transpose().cast<double>() + o.t;
      nearest_offset = Rt_T * (c - w.t);
    }
    const Vec3d rel_pos = Rt_T * (w.t - current.t);
    const Eigen::Matrix<double, 6, 1> rel_rot = matrix_to_6d(Rt_T * w.R);
    float* row = out + static_cast<size_t>(i + half) * TrajectoryConfig::kValuesPerSample;
    for (int c = 0; c < 3; ++c) row[c] = static_cast<float>(nearest_offset[c]);
    for (int c = 0; c < 3; ++c) row[3 + c] = static_cast<float>(rel_pos[c]);
    for (int c = 0; c < 6; ++c) row[6 + c] = static_cast<float>(rel_rot[c]);
  }
}

}  // namespace gears
