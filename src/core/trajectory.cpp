/// @file
/// @brief Rigid trajectories: interpolation and resampling.
#include "gears/core/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"

namespace gears {

Trajectory Trajectory::from_arrays(const Points& position, const Points& axis_angle, double fps) {
  GEARS_CHECK(position.rows() == axis_angle.rows(), "trajectory has ", position.rows(),
              " positions but ", axis_angle.rows(), " orientations; give one of each per frame");
  GEARS_CHECK(fps > 0, "trajectory frame rate must be positive, got ", fps);
  Trajectory traj;
  traj.fps = fps;
  traj.poses.reserve(position.rows());
  for (Eigen::Index i = 0; i < position.rows(); ++i) {
    traj.poses.push_back(RigidTransform::from_axis_angle(
        axis_angle.row(i).transpose().cast<double>(), position.row(i).transpose().cast<double>()));
  }
  return traj;
}

Points Trajectory::positions() const {
  Points P(size(), 3);
  for (int i = 0; i < size(); ++i) P.row(i) = poses[i].t.cast<float>().transpose();
  return P;
}

Points Trajectory::axis_angles() const {
  Points A(size(), 3);
  for (int i = 0; i < size(); ++i)
    A.row(i) = matrix_to_axis_angle(poses[i].R).cast<float>().transpose();
  return A;
}

RigidTransform Trajectory::at_frame(double frame) const {
  GEARS_CHECK(!poses.empty(), "cannot interpolate an empty trajectory");
  frame = std::clamp(frame, 0.0, static_cast<double>(size() - 1));
  const int i0 = static_cast<int>(std::floor(frame));
  const int i1 = std::min(i0 + 1, size() - 1);
  const double w = frame - i0;
  const RigidTransform& a = poses[i0];
  const RigidTransform& b = poses[i1];
  const Eigen::Quaterniond q = slerp(Eigen::Quaterniond(a.R), Eigen::Quaterniond(b.R), w);
  return {q.toRotationMatrix(), (1.0 - w) * a.t + w * b.t};
}

RigidTransform Trajectory::at_time(double seconds) const {
  return at_frame(seconds * fps);
}

Trajectory Trajectory::resampled(double new_fps) const {
  GEARS_CHECK(new_fps > 0, "resampling frame rate must be positive, got ", new_fps);
  Trajectory out;
  out.fps = new_fps;
  const int n = static_cast<int>(std::floor(duration() * new_fps + 1e-9)) + 1;
  out.poses.reserve(n);
  for (int i = 0; i < n && !poses.empty(); ++i) out.poses.push_back(at_time(i / new_fps));
  return out;
}

}  // namespace gears
