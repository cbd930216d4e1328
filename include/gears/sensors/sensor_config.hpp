/// @file
/// @brief Settings of the virtual sensors (paper §3.1–3.2, §3.6; DESIGN §5). The model
/// configuration (gears/nn/config.hpp) holds one of each.
#pragma once

#include <array>

namespace gears {

/// Cube sensor of paper §3.1 (Eq. 1): a box rigidly attached to the wrist.
struct CubeSensorConfig {
  double side = 0.24;                               ///< box side length (m)
  std::array<double, 3> offset{-0.12, -0.12, 0.0};  ///< box centre in the wrist frame (m)
  int num_points = 2000;                            ///< N points (xyz + normal) per frame
  int surface_samples = 20000;  ///< dense samples per object the crop is taken from
};

/// Trajectory features of the JointInitNet: samples at t + step·i, i = −(samples−1)/2 … +.
struct TrajectoryConfig {
  int samples = 21;   ///< odd number of samples centred on the current frame
  int step = 3;       ///< frames between samples
  double fps = 30.0;  ///< frame rate the step refers to
  /// Values per sample: nearest object point (3) + relative position (3) + 6D rotation (6).
  static constexpr int kValuesPerSample = 12;
  int feature_dim() const { return samples * kValuesPerSample; }
};

/// Joint-local sensor of paper §3.2 (Eq. 5–6).
struct LocalSensorConfig {
  double radius = 0.025;       ///< ball radius r (m); 0 disables local features (Table 3)
  int max_points = 300;        ///< K points per joint, padded with a mask channel
  int surface_samples = 4000;  ///< surface samples per object the ball query runs over
};

/// The joint ray sensor (not in the paper; joint_ray_sensor.hpp): rays along fixed directions
/// of each joint's template frame, reading how far the object's surface is.
struct RaySensorConfig {
  int directions = 0;          ///< R rays per joint (ray_directions(R)); 0 disables the sensor
  double max_distance = 0.06;  ///< range of every ray (m), beyond the joint-local ball
};

}  // namespace gears
