/// @file
/// @brief The joint ray sensor (not in the paper): from each joint, rays along fixed directions
/// of its template frame T_k, each reading the distance to the object's surface up to a range
/// beyond the joint-local ball. Where a finger would touch if it curled further lies along the
/// finger's palmar rays, which the ball of radius r around a misplaced joint may not reach.
#pragma once

#include <vector>

#include "gears/core/transform.hpp"
#include "gears/core/types.hpp"
#include "gears/geometry/mesh_query.hpp"

namespace gears {

/// `count` unit directions spread evenly over the sphere (a Fibonacci lattice, the same for
/// every call), #count by 3. Throws gears::Error for count < 1.
Points ray_directions(int count);

/// Reads the sensor for one frame into `out` (#J by R, R = directions.rows()), J =
/// frames.size(). frames[k] is T_k (rotation R_k template → frame, origin j_k the joint); the
/// object is `object`'s mesh posed by `object_pose` in the same frame. Ray i of joint k starts
/// at j_k along R_k d_i; its value is the distance to the first surface crossing divided by
/// max_distance (m), or 1 when there is none within it. A joint inside the object reads
/// the distance to where its ray leaves. Throws gears::Error for max_distance ≤ 0.
void read_joint_ray_sensor(const MeshQuery& object, const RigidTransform& object_pose,
                           const std::vector<RigidTransform>& frames, const Points& directions,
                           double max_distance, float* out);

}  // namespace gears
