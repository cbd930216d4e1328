/// @file
/// @brief Quality of a posed hand against an object (DESIGN §6): penetration depth, finger
/// contacts and grasp stability; the intersection volume comes from geometry/voxelize.hpp.
#pragma once

#include <cstdint>
#include <vector>

#include "gears/core/types.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// Finger of every hand vertex in FingerBit order (0 thumb, 1 index, 2 middle, 3 ring,
/// 4 pinky), or −1 for the palm: the finger of the vertex's dominant skinning joint.
/// Returns #V entries.
std::vector<int> vertex_fingers(const HandModel& hand);

/// Finger (FingerBit order) of skinned joint k (0–15), −1 for the wrist.
int joint_finger(int k);

/// Signed distance of hand vertices to an object: negative inside. Vertices farther than
/// `cutoff` outside the object's bounding box are not queried and get +cutoff (they can be
/// neither inside nor in contact), which makes a hand far from a small object cheap.
/// #N by 3 vertices → #N distances.
Eigen::VectorXf hand_signed_distances(const MeshQuery& object, const Points& hand_verts,
                                      float cutoff = 0.01f);

/// Penetration depth (m, DESIGN §6): the largest distance to the surface among the hand
/// vertices inside the object, 0 when none is inside. #N by 3 vertices.
float penetration_depth(const MeshQuery& object, const Points& hand_verts);

/// FingerBit set of the fingers touching the object: a finger touches when one of its
/// vertices lies within `threshold` of the surface or inside. hand_verts #V by 3,
/// vertex_finger #V (from vertex_fingers).
uint8_t finger_contacts(const MeshQuery& object, const Points& hand_verts,
                        const std::vector<int>& vertex_finger, float threshold = 0.002f);

/// Grasp-stability residual of the contacts: |Σ_i n_i| / count, where n_i is the outward
/// surface normal at the closest object point of the contact vertex nearest the surface,
/// one per touching finger plus the palm (the vertices within `threshold` or inside). 0 when
/// the contact normals cancel (opposing contacts, a force-closure proxy), 1 when they all
/// point the same way or there is at most one contact. Same inputs as finger_contacts.
float contact_normal_residual(const MeshQuery& object, const Points& hand_verts,
                              const std::vector<int>& vertex_finger, float threshold = 0.002f);

/// Settings of measure_grasp.
struct GraspQualityOptions {
  double voxel_pitch = 0.005;        ///< m, voxel side of the intersection volume
  float contact_threshold = 0.002f;  ///< m, contact distance
};

/// The figures of one posed hand against one object.
struct GraspQuality {
  float penetration_depth = 0;    ///< m
  float intersection_volume = 0;  ///< m³; −1 when not measured (measure_grasp stops early)
  uint8_t contact_fingers = 0;    ///< FingerBit set
  float stability = 1;            ///< contact_normal_residual

  int num_contact_fingers() const;
};

struct GraspAcceptance;

/// Measures a posed hand mesh (#V vertices with the hand's faces) against an object. With
/// `stop_early`, the (costlier) intersection volume is not computed, and stays −1, when the
/// penetration depth or the contacts already fail that rule.
GraspQuality measure_grasp(const MeshQuery& object, const TriangleMesh& hand_mesh,
                           const std::vector<int>& vertex_finger,
                           const GraspQualityOptions& options = {},
                           const GraspAcceptance* stop_early = nullptr);

/// The acceptance rule of static grasps (issue 4): penetration under 2 mm, intersection
/// volume under 1 cm³, at least three fingers touching with the thumb among them.
struct GraspAcceptance {
  float max_penetration_depth = 0.002f;   ///< m
  float max_intersection_volume = 1e-6f;  ///< m³
  int min_contact_fingers = 3;
  bool require_thumb = true;

  /// Whether q meets every bound (an unmeasured volume fails).
  bool accepts(const GraspQuality& q) const;
  /// The contact part of the rule alone (the cheap check done before the volume).
  bool accepts_contacts(uint8_t contact_fingers) const;
};

}  // namespace gears
