/// @file
/// @brief The joint ray sensor: first surface crossings along T_k-fixed rays.
#include "gears/sensors/joint_ray_sensor.hpp"

#include <cmath>

#include "gears/core/error.hpp"

namespace gears {

Points ray_directions(int count) {
  GEARS_CHECK(count >= 1, "ray_directions: ", count, " directions, expected at least 1");
  Points d(count, 3);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));  // the golden angle
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    d.row(i) = Eigen::RowVector3f(static_cast<float>(rho * std::cos(phi)),
                                  static_cast<float>(rho * std::sin(phi)), static_cast<float>(z));
  }
  return d;
}

void read_joint_ray_sensor(const MeshQuery& object, const RigidTransform& object_pose,
                           const std::vector<RigidTransform>& frames, const Points& directions,
                           double max_distance, float* out) {
  GEARS_CHECK(max_distance > 0.0, "joint ray sensor: max_distance ", max_distance,
              " m, expected > 0");
  const float range = static_cast<float>(max_distance);
  const int R = static_cast<int>(directions.rows());
  // Rays are cast in the object's template frame, where its BVH is built.
  const RigidTransform to_object = object_pose.inverse();
  for (size_t k = 0; k < frames.size(); ++k) {
    const Vec3 origin = to_object.apply(frames[k].t).cast<float>();
    const Mat3 A = (to_object.R * frames[k].R).cast<float>();
    for (int i = 0; i < R; ++i) {
      const Vec3 dir = A * directions.row(i).transpose();
      const std::vector<RayHit> hits = object.ray_hits(origin, dir, range);
      out[k * R + i] = hits.empty() ? 1.0f : hits.front().t / range;
    }
  }
}

}  // namespace gears
