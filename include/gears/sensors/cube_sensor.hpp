/// @file
/// @brief The cube sensor of paper §3.1: the object surface inside a box rigidly attached to
/// the wrist, expressed in the wrist frame (Eq. 1).
#pragma once

#include <cstdint>

#include "gears/core/transform.hpp"
#include "gears/sensors/object_surface.hpp"
#include "gears/sensors/sensor_config.hpp"

namespace gears {

/// Values per cube point: position (3) and normal (3), wrist frame.
constexpr int kCubePointValues = 6;

/// Reads the cube sensor for one frame into `out` (#N by 6, row-major, N = config.num_points):
/// the object posed by `object_pose` (V_O^t = R_O^t V_O + o^t), cropped by the box centred at
/// config.offset with side config.side in the wrist frame, then N of the samples inside drawn
/// uniformly (so area-weighted, as the samples are), with replacement only when fewer than N
/// lie inside. P̃ = R_Hᵀ (P − w) (Eq. 1; R_H maps wrist to world). Returns the number of
/// samples inside the box; 0 leaves `out` all zeros (the empty-crop flag).
int read_cube_sensor(const ObjectSurface& surface, const RigidTransform& object_pose,
                     const RigidTransform& wrist_pose, const CubeSensorConfig& config,
                     uint64_t seed, float* out);

}  // namespace gears
