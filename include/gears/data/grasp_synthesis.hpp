/// @file
/// @brief Static grasp synthesis (issue 4; replaces GraspIt, which made ObMan's grasps): wrist
/// poses sampled around an object, then the hand pose optimised with LibTorch Adam against
/// the object's signed-distance grid, and the results filtered by exact quality checks.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gears/data/grasp_quality.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

/// Weights of the optimisation energy (per candidate; lengths in metres, angles in radians).
struct GraspEnergyWeights {
  float contact = 1.0f;        ///< per target part: distance of its nearest candidate vertex
  float penetration = 300.0f;  ///< Σ relu(margin − sdf)² over the hand's sample vertices
  float joint_limits = 10.0f;  ///< Σ squared excess beyond the hand's joint limits
  float pose_prior = 0.02f;    ///< Σ squared difference to the relaxed mean pose
  float stability = 0.05f;     ///< |Σ c_i n_i|² / (Σ c_i)², contact normals that cancel
  float support = 300.0f;      ///< Σ relu(plane + support_margin − z)² over the sample vertices
};

/// Settings of synthesize_grasps. Every field has a sensible default.
struct GraspSynthesisOptions {
  int count = 32;                   ///< accepted grasps wanted
  int batch_size = 64;              ///< candidates optimised at once (3 per missing grasp, ≥ 16)
  int max_batches = 16;             ///< give up after this many batches
  int stage1_steps = 40;            ///< Adam steps on global orientation and translation only
  int stage2_steps = 110;           ///< Adam steps on everything
  float precision_fraction = 0.5f;  ///< share of precision (thumb + 2–3 fingertips) candidates
  /// Share of each finger pre-shape range drawn at random around its middle. 0: every
  /// candidate of a type starts its fingers from the same pre-shape, so where they close onto
  /// the object follows from the wrist and the geometry alone, as a real hand closes until
  /// contact (a learner can read that from the inputs); 1: uniform over the whole range,
  /// which makes the finger placement partly random for the same wrist and object.
  float preshape_jitter = 0.0f;
  /// m: precision grasps of objects whose longest side is at least this also bring the ring
  /// finger to the surface (a four-finger pinch); smaller ones are pinched with three.
  float four_finger_extent = 0.1f;
  float betas_std = 0.0f;        ///< hand shape drawn from N(0, std²) per candidate (0: mean)
  float sdf_pitch = 0.0f;        ///< SDF grid spacing (m); 0: 2.5 mm
  int sample_vertices = 700;     ///< hand vertices in the penetration term (exact check later)
  float dedup_distance = 0.01f;  ///< m, mean joint distance under which grasps are duplicates
  /// Approach directions (outward surface normals at the sampled contact point) with a lower
  /// z are not sampled: a reach from below the horizontal starts under the table.
  float min_approach_z = 0.0f;
  /// The object rests on its lowest point along z, as sequence synthesis places it on the
  /// table: no sampled start, no optimised vertex and no accepted grasp goes below that plane.
  bool support_plane = true;
  float support_margin = 0.004f;     ///< m, clearance above the plane kept by the energy term
  float support_clearance = 0.001f;  ///< m, lowest hand vertex of an accepted grasp above it
  int support_tries = 16;            ///< start draws per candidate to find one above the plane
  /// m, how far behind the grasp sequence synthesis starts the reach, along the negative palm
  /// normal in the mean pose ((approach_frames − 1) · reach_speed / fps); that start hand is
  /// kept start_clearance above the plane by the energy and support_clearance by the
  /// acceptance rule. 0: no start check.
  float reach_distance = 0.29f;
  float start_clearance = 0.015f;  ///< m
  GraspEnergyWeights weights;
  GraspQualityOptions quality;
  GraspAcceptance acceptance;
};

/// Progress of synthesize_grasps: accepted grasps so far, candidates tried so far.
using GraspProgress = std::function<void(int accepted, int tried)>;

/// Counters of one synthesize_grasps call.
struct GraspSynthesisStats {
  int tried = 0;                 ///< candidates optimised
  int accepted = 0;              ///< candidates that met the acceptance rule
  int duplicates = 0;            ///< accepted but dropped as near-identical to a kept grasp
  int rejected_penetration = 0;  ///< failed the penetration-depth bound
  int rejected_contacts = 0;     ///< too few fingers touching, or not the thumb
  int rejected_volume = 0;       ///< failed only the intersection-volume bound
  int rejected_support = 0;      ///< met the rest but had a hand vertex below the support plane
  double optimise_seconds = 0;   ///< time in the LibTorch optimisation
  double check_seconds = 0;      ///< time in the exact checks
};

/// The support plane's height: the object's lowest vertex z (the template frame's z is the
/// resting up axis; SequenceSynthesizer puts this point on the table).
float support_plane_z(const TriangleMesh& object);

/// Synthesises up to options.count distinct grasps of `object` (a closed mesh in its template
/// frame, metres) with `hand` (a right hand). Power grasps (all fingers and the palm) and
/// precision grasps (the thumb and 2–3 fingertips) from approach directions over the object's
/// surface; each kept grasp meets options.acceptance when measured on the final hand mesh,
/// keeps every hand vertex (and, reach_distance > 0, the reach's noise-free start) above the
/// support plane when support_plane is set, and carries its quality figures. Deterministic for a
/// seed at a fixed torch thread count. Throws gears::Error for an empty object or a left hand.
std::vector<StaticGrasp> synthesize_grasps(const HandModel& hand, const TriangleMesh& object,
                                           const std::string& name,
                                           const GraspSynthesisOptions& options, uint64_t seed,
                                           const GraspProgress& progress = {},
                                           GraspSynthesisStats* stats = nullptr);

/// The hand parameters of a grasp as pose_hand takes them.
HandPose grasp_hand_pose(const StaticGrasp& grasp);

/// Mean distance (m) between the 21 joints of two grasps (the dedup and diversity measure).
float grasp_distance(const HandModel& hand, const StaticGrasp& a, const StaticGrasp& b);

}  // namespace gears
