/// @file
/// @brief Sequence synthesis from a static grasp (paper §3.5, Eq. 15–17): a reach from a noisy
/// mean pose to the grasp, then a hold-and-carry phase in which hand and object move rigidly.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "gears/core/sequence.hpp"
#include "gears/core/transform.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

/// Settings of sequence synthesis; every default is explained in docs/DATA.md.
struct SequenceSynthesisOptions {
  double fps = 30.0;         ///< frame rate of the output (DESIGN §3)
  int approach_frames = 30;  ///< frames of the reach, the grasp included (the last of them)
  int carry_frames = 30;     ///< frames of the hold-and-carry phase after the grasp; 0 = none
  /// Mean reach speed in m/s; the start is (approach_frames − 1) · reach_speed / fps behind the
  /// grasp along the negative palm normal.
  double reach_speed = 0.3;
  double pose_noise = 0.1;    ///< σ (rad) per axis-angle component added to the mean pose
  double orient_noise = 0.2;  ///< σ (rad) per component of the global-orientation perturbation
  bool ease = true;           ///< minimum-jerk time warp of the reach (zero speed at both ends)
  /// Sequences whose largest per-frame hand–object intersection volume exceeds this (m³) are
  /// dropped (paper §3.5).
  double max_intersection_volume = 2e-6;
  double voxel_pitch = 0.005;        ///< m, voxel size of the intersection volume (DESIGN §6)
  double min_start_distance = 0.01;  ///< m, hand–object clearance required at frame 0
  /// Drop sequences in which a hand vertex goes below the table (z < −table_tolerance); the
  /// object starts resting on z = 0.
  bool table_check = true;
  double table_tolerance = 0.005;  ///< m
  double place_radius = 0.2;       ///< m, the object's start xy is uniform in ±place_radius
  // Carry: lift by [lift_min, lift_max], tilt by up to max_tilt (rad) about a random
  // horizontal axis through the centroid, move up to max_shift (m) horizontally, then put the
  // object down again turned by up to max_yaw (rad) about the vertical.
  double lift_min = 0.08;
  double lift_max = 0.25;
  double max_tilt = 0.8;
  double max_shift = 0.2;
  double max_yaw = 1.5;

  /// Throws gears::Error naming the option when a value is out of range.
  void validate() const;
};

/// Why a candidate sequence was dropped.
enum class SequenceReject {
  kNone,            ///< accepted
  kStartInContact,  ///< frame 0 closer to the object than min_start_distance
  kIntersection,    ///< largest per-frame intersection volume above the threshold
  kBelowTable,      ///< a hand vertex below the table
};

/// "accepted", "start_in_contact", "intersection", "below_table".
std::string sequence_reject_name(SequenceReject r);

/// A synthesised sequence and the figures it was judged by.
struct SynthesizedSequence {
  SequenceReject reject = SequenceReject::kNone;
  bool accepted() const { return reject == SequenceReject::kNone; }
  /// The clip (DESIGN §4 keys: inputs and hand ground truth), world frame; obj_mesh is the
  /// string given to synthesize(). Filled even when rejected, for inspection.
  Sequence sequence;
  int grasp_frame = 0;                 ///< index of the grasp frame (approach_frames − 1)
  double max_intersection_volume = 0;  ///< m³, over the reach
  double start_distance = 0;           ///< m, hand–object distance at frame 0 (< 0 inside)
  double min_hand_z = 0;               ///< m, lowest hand vertex over all frames
};

/// Moves a posed hand rigidly: the parameters (orient, transl) whose posing equals applying
/// `move` to the posed vertices. orient' = R·orient, transl' = R(J0 + transl) + t − J0 with J0
/// the shaped rest wrist joint (`rest_wrist`), because orient rotates about that joint.
void move_hand_rigidly(const RigidTransform& move, const Vec3& rest_wrist, Vec3& orient,
                       Vec3& transl);

/// The hand's palm normal (unit, world) for global orientation `orient`: the palm faces −y in
/// the rest pose (DESIGN §3), for right and mirrored left hands alike.
Vec3 palm_normal(const Vec3& orient);

/// The reach's start pose (45 values): hands_mean when the model has one, else a relaxed
/// pose (the four fingers flexed 0.15 rad at each joint about z, the thumb straight).
Eigen::VectorXf mean_hand_pose(const HandModel& model);

/// The relaxed hand at the origin, the pose of a hand with no object within reach:
/// mean_hand_pose, zero global orientation and translation, shape `betas` (empty: the mean
/// shape).
HandPose relaxed_hand_pose(const HandModel& model, const Eigen::VectorXf& betas);

/// Synthesises sequences of one object from its grasps. Holds the object's inside/distance
/// query, so construct one per object and call synthesize() per grasp. The model and mesh are
/// copied.
class SequenceSynthesizer {
 public:
  /// `object` is the template mesh (the grasps' frame), closed for the intersection volume.
  SequenceSynthesizer(const HandModel& model, const TriangleMesh& object,
                      SequenceSynthesisOptions options = {});
  ~SequenceSynthesizer();
  SequenceSynthesizer(SequenceSynthesizer&&) noexcept;
  SequenceSynthesizer& operator=(SequenceSynthesizer&&) noexcept;

  const SequenceSynthesisOptions& options() const;

  /// One sequence from `grasp` (template frame, the model's side): the object placed on
  /// z = 0 with a random yaw and position, the reach of Eq. 15–17 ending at the grasp on frame
  /// approach_frames − 1, then the carry. Deterministic in `seed`. `obj_mesh` becomes
  /// Sequence::obj_mesh. Length approach_frames + carry_frames.
  SynthesizedSequence synthesize(const StaticGrasp& grasp, const std::string& obj_mesh,
                                 uint64_t seed) const;

  /// Hand–object intersection volume (m³) of one posed hand (#V by 3 vertices, template frame
  /// of the object): geometry's intersection_volume with pitch voxel_pitch (DESIGN §6).
  double intersection_volume(const Points& hand_verts) const;
  /// Smallest hand-vertex distance to the object surface (m), negative when a vertex is inside.
  double min_distance(const Points& hand_verts) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace gears
