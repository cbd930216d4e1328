/// @file
/// @brief Cube sensor (paper §3.1, Eq. 1).
#include "gears/sensors/cube_sensor.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace gears {

int read_cube_sensor(const ObjectSurface& surface, const RigidTransform& object_pose,
                     const RigidTransform& wrist_pose, const CubeSensorConfig& config,
                     uint64_t seed, float* out) {
  const int n_out = config.num_points;
  std::fill(out, out + static_cast<size_t>(n_out) * kCubePointValues, 0.0f);

  // One transform object → wrist frame: x_w = R_Hᵀ (R_O x + o − w).
  const RigidTransform to_wrist = wrist_pose.inverse() * object_pose;
  const Mat3 R = to_wrist.R.cast<float>();
  const Vec3 t = to_wrist.t.cast<float>();
  const Vec3 lo = Vec3(static_cast<float>(config.offset[0]), static_cast<float>(config.offset[1]),
                       static_cast<float>(config.offset[2])) -
                  Vec3::Constant(static_cast<float>(0.5 * config.side));
  const Vec3 hi = lo + Vec3::Constant(static_cast<float>(config.side));

  const Points& P = surface.points();
  const Points& N = surface.normals();
  std::vector<int> inside;
  inside.reserve(1024);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Vec3 q = R * P.row(i).transpose() + t;
    if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) {
      inside.push_back(static_cast<int>(i));
    }
  }
  const int m = static_cast<int>(inside.size());
  if (m == 0) return 0;

  // N of the m inside samples: a partial Fisher–Yates shuffle without replacement, then
  // uniform draws with replacement for the rest when m < N. Our own index mapping keeps the
  // choice identical across standard libraries.
  std::mt19937_64 rng(seed);
  auto below = [&rng](uint64_t bound) { return static_cast<int>(rng() % bound); };
  const int distinct = std::min(m, n_out);
  for (int i = 0; i < distinct; ++i) std::swap(inside[i], inside[i + below(m - i)]);
  for (int k = 0; k < n_out; ++k) {
    const int src = k < distinct ? inside[k] : inside[below(m)];
    const Vec3 q = R * P.row(src).transpose() + t;
    const Vec3 nq = R * N.row(src).transpose();
    float* row = out + static_cast<size_t>(k) * kCubePointValues;
    row[0] = q.x(), row[1] = q.y(), row[2] = q.z();
    row[3] = nq.x(), row[4] = nq.y(), row[5] = nq.z();
  }
  return m;
}

}  // namespace gears
