/// @file
/// @brief Joint-local geometry sensor (paper §3.2, Eq. 5–6).
#include "gears/sensors/joint_local_sensor.hpp"

#include <algorithm>

namespace gears {

std::vector<int> read_joint_local_sensor(const ObjectSurface& surface,
                                         const RigidTransform& object_pose,
                                         const std::vector<RigidTransform>& frames,
                                         const LocalSensorConfig& config, float* out) {
  const int J = static_cast<int>(frames.size());
  const int K = config.max_points;
  std::fill(out, out + static_cast<size_t>(J) * K * kLocalPointValues, 0.0f);
  std::vector<int> counts(J, 0);
  if (config.radius <= 0.0 || K <= 0 || surface.size() == 0) return counts;

  // Query in the object's template frame, where the samples are indexed.
  const RigidTransform to_object = object_pose.inverse();
  Points queries(J, 3);
  for (int k = 0; k < J; ++k)
    queries.row(k) = to_object.apply(frames[k].t).cast<float>().transpose();
  const NeighbourTable table =
      surface.index().radius_query_batch(queries, static_cast<float>(config.radius), K);

  const Points& P = surface.points();
  const Points& N = surface.normals();
  for (int k = 0; k < J; ++k) {
    // Template-frame coordinates of an object-frame sample: R_kᵀ R_O (p − q_k), q_k = joint in
    // object frame; the same as R_kᵀ (p_world − j_k) without posing every sample.
    const Mat3 A = (frames[k].R.transpose() * object_pose.R).cast<float>();
    const Vec3 q = queries.row(k).transpose();
    counts[k] = table.counts[k];
    for (int i = 0; i < table.counts[k]; ++i) {
      const int idx = table.indices(k, i);
      const Vec3 p = A * (P.row(idx).transpose() - q);
      const Vec3 n = A * N.row(idx).transpose();
      float* row = out + (static_cast<size_t>(k) * K + i) * kLocalPointValues;
      row[0] = p.x(), row[1] = p.y(), row[2] = p.z();
      row[3] = n.x(), row[4] = n.y(), row[5] = n.z();
      row[6] = 1.0f;
    }
  }
  return counts;
}

}  // namespace gears
