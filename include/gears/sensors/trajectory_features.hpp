/// @file
/// @brief The hand-trajectory input of the JointInitNet (paper §3.1): wrist samples around the
/// current frame, canonicalised to the current wrist (DESIGN §5).
#pragma once

#include "gears/core/trajectory.hpp"
#include "gears/sensors/object_surface.hpp"
#include "gears/sensors/sensor_config.hpp"

namespace gears {

/// Writes config.feature_dim() values for frame `t` of `wrist` into `out`: for each of the
/// config.samples samples at time t/fps + i·step/config.fps (i centred on 0; clamped to the
/// sequence ends), in the frame of the wrist at t:
///   (c − w_i) — the nearest object surface sample c to the sampled wrist w_i (3),
///   (w_i − w_t) — the sampled wrist position (3),
///   6D code of R_tᵀ R_i — the sampled wrist orientation (6).
/// `wrist` and `object` have the same frame rate and length.
void trajectory_features(const Trajectory& wrist, const Trajectory& object,
                         const ObjectSurface& surface, int t, const TrajectoryConfig& config,
                         float* out);

}  // namespace gears
