/// @brief Grasp quality figures against an object (DESIGN §6).
#include "gears/data/grasp_quality.hpp"

#include <algorithm>
#include <bitset>
#include <limits>

#include "gears/core/error.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/voxelize.hpp"

namespace gears {

int joint_finger(int k) {
  // MANO order: 1–3 index, 4–6 middle, 7–9 pinky, 10–12 ring, 13–15 thumb → FingerBit order.
  static constexpr int kFinger[kNumSkinJoints] = {-1, 1, 1, 1, 2, 2, 2, 4, 4, 4, 3, 3, 3, 0, 0, 0};
  GEARS_CHECK(k >= 0 && k < kNumSkinJoints, "joint_finger: joint ", k, " outside 0–15");
  return kFinger[k];
}

std::vector<int> vertex_fingers(const HandModel& hand) {
  std::vector<int> out(hand.num_verts());
  for (int v = 0; v < hand.num_verts(); ++v) {
    int k = 0;
    hand.weights.row(v).maxCoeff(&k);
    out[v] = joint_finger(k);
  }
  return out;
}

Eigen::VectorXf hand_signed_distances(const MeshQuery& object, const Points& hand_verts,
                                      float cutoff) {
  const int n = static_cast<int>(hand_verts.rows());
  Eigen::VectorXf d = Eigen::VectorXf::Constant(n, cutoff);
  Eigen::AlignedBox3f box = object.mesh().bounding_box();
  box.min().array() -= cutoff;
  box.max().array() += cutoff;
  std::vector<int> near;
  for (int i = 0; i < n; ++i)
    if (box.contains(hand_verts.row(i).transpose())) near.push_back(i);
  if (near.empty()) return d;
  Points q(static_cast<int>(near.size()), 3);
  for (size_t i = 0; i < near.size(); ++i) q.row(static_cast<int>(i)) = hand_verts.row(near[i]);
  const Eigen::VectorXf s = object.signed_distance_batch(q);
  for (size_t i = 0; i < near.size(); ++i) d[near[i]] = s[static_cast<int>(i)];
  return d;
}

float penetration_depth(const MeshQuery& object, const Points& hand_verts) {
  const Eigen::VectorXf d = hand_signed_distances(object, hand_verts);
  return d.size() == 0 ? 0.0f : std::max(0.0f, -d.minCoeff());
}

namespace {

uint8_t contacts_from_distances(const Eigen::VectorXf& d, const std::vector<int>& vertex_finger,
                                float threshold) {
  GEARS_CHECK(static_cast<int>(vertex_finger.size()) == d.size(),
              "finger_contacts: ", vertex_finger.size(), " vertex fingers for ", d.size(),
              " vertices");
  uint8_t bits = 0;
  for (int i = 0; i < d.size(); ++i)
    if (d[i] <= threshold && vertex_finger[i] >= 0)
      bits |= static_cast<uint8_t>(1u << vertex_finger[i]);
  return bits;
}

float residual_from_distances(const MeshQuery& object, const Points& hand_verts,
                              const Eigen::VectorXf& d, const std::vector<int>& vertex_finger,
                              float threshold) {
  // The vertex nearest the surface (deepest when inside) of each touching part: palm = slot 5.
  std::array<int, 6> best;
  best.fill(-1);
  for (int i = 0; i < d.size(); ++i) {
    if (d[i] > threshold) continue;
    const int slot = vertex_finger[i] < 0 ? 5 : vertex_finger[i];
    if (best[slot] < 0 || d[i] < d[best[slot]]) best[slot] = i;
  }
  const Points fn = object.mesh().face_normals();
  Vec3 sum = Vec3::Zero();
  int count = 0;
  for (int i : best) {
    if (i < 0) continue;
    const ClosestPoint cp = object.closest_point(hand_verts.row(i).transpose());
    if (cp.face < 0) continue;
    sum += fn.row(cp.face).transpose();
    ++count;
  }
  return count <= 1 ? 1.0f : sum.norm() / static_cast<float>(count);
}

}  // namespace

uint8_t finger_contacts(const MeshQuery& object, const Points& hand_verts,
                        const std::vector<int>& vertex_finger, float threshold) {
  return contacts_from_distances(hand_signed_distances(object, hand_verts, 2 * threshold),
                                 vertex_finger, threshold);
}

float contact_normal_residual(const MeshQuery& object, const Points& hand_verts,
                              const std::vector<int>& vertex_finger, float threshold) {
  const Eigen::VectorXf d = hand_signed_distances(object, hand_verts, 2 * threshold);
  return residual_from_distances(object, hand_verts, d, vertex_finger, threshold);
}

int GraspQuality::num_contact_fingers() const {
  return static_cast<int>(std::bitset<8>(contact_fingers & 31u).count());
}

GraspQuality measure_grasp(const MeshQuery& object, const TriangleMesh& hand_mesh,
                           const std::vector<int>& vertex_finger,
                           const GraspQualityOptions& options, const GraspAcceptance* stop_early) {
  GraspQuality q;
  const Eigen::VectorXf d =
      hand_signed_distances(object, hand_mesh.vertices, 2 * options.contact_threshold);
  q.penetration_depth = d.size() == 0 ? 0.0f : std::max(0.0f, -d.minCoeff());
  q.contact_fingers = contacts_from_distances(d, vertex_finger, options.contact_threshold);
  q.stability = residual_from_distances(object, hand_mesh.vertices, d, vertex_finger,
                                        options.contact_threshold);
  if (stop_early && (q.penetration_depth >= stop_early->max_penetration_depth ||
                     !stop_early->accepts_contacts(q.contact_fingers))) {
    q.intersection_volume = -1;
    return q;
  }
  const MeshQuery hand(hand_mesh);
  q.intersection_volume =
      static_cast<float>(intersection_volume(hand, object, options.voxel_pitch));
  return q;
}

bool GraspAcceptance::accepts_contacts(uint8_t contact_fingers) const {
  if (require_thumb && (contact_fingers & kThumbBit) == 0) return false;
  return static_cast<int>(std::bitset<8>(contact_fingers & 31u).count()) >= min_contact_fingers;
}

bool GraspAcceptance::accepts(const GraspQuality& q) const {
  return q.penetration_depth < max_penetration_depth && q.intersection_volume >= 0 &&
         q.intersection_volume < max_intersection_volume && accepts_contacts(q.contact_fingers);
}

}  // namespace gears
