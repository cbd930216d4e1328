/// @file
/// @brief A rigid trajectory sampled at a frame rate, with time interpolation and resampling.
#pragma once

#include <vector>

#include "gears/core/transform.hpp"
#include "gears/core/types.hpp"

namespace gears {

/// Poses of one rigid thing (a wrist, an object) at a constant frame rate.
struct Trajectory {
  double fps = 30.0;
  std::vector<RigidTransform> poses;

  int size() const { return static_cast<int>(poses.size()); }
  /// Seconds from the first to the last frame.
  double duration() const { return poses.size() < 2 ? 0.0 : (poses.size() - 1) / fps; }

  /// From #T by 3 positions and #T by 3 axis-angle orientations.
  static Trajectory from_arrays(const Points& position, const Points& axis_angle, double fps);
  /// #T by 3 positions.
  Points positions() const;
  /// #T by 3 axis-angle orientations.
  Points axis_angles() const;

  /// The pose at time `seconds`, clamped to the ends: lerp of translation, slerp of rotation.
  RigidTransform at_time(double seconds) const;
  /// The pose at fractional frame index `frame`, clamped to the ends.
  RigidTransform at_frame(double frame) const;
  /// Resamples to a new frame rate over the same duration.
  Trajectory resampled(double new_fps) const;
};

}  // namespace gears
