/// @file
/// @brief The joint-local geometry sensor of paper §3.2: object surface points (with normals)
/// within radius r of each joint, moved into the joint's template frame T_k (Eq. 5–6).
#pragma once

#include <vector>

#include "gears/core/transform.hpp"
#include "gears/sensors/object_surface.hpp"
#include "gears/sensors/sensor_config.hpp"

namespace gears {

/// Values per local point: position (3), normal (3), mask (1).
constexpr int kLocalPointValues = 7;

/// Reads the sensor for one frame into `out` (#J by K by 7, K = config.max_points), where J is
/// frames.size(). frames[k] is T_k: rotation R_k (template → world) and origin j_k (the joint).
/// For joint k, the at most K surface samples nearest to j_k with |p − j_k| ≤ r, in the posed
/// object (V_O^t = R_O^t V_O + o^t), give p̄ = R_kᵀ (p − j_k) and n̄ = R_kᵀ n with mask 1
/// (Eq. 6); the rest of the row is zeros with mask 0. r = 0 (the Table 3 ablation) gives all
/// zeros. Joints, frames and the object pose must be in one frame (world or wrist).
/// Returns the number of points found per joint.
std::vector<int> read_joint_local_sensor(const ObjectSurface& surface,
                                         const RigidTransform& object_pose,
                                         const std::vector<RigidTransform>& frames,
                                         const LocalSensorConfig& config, float* out);

}  // namespace gears
