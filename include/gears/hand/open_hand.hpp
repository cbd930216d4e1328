/// @file
/// @brief The open hand: gears' own procedurally generated MANO-layout hand (the default,
/// since MANO is licensed and may not ship). See docs/HAND.md.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "gears/core/types.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// Number of open-hand shape components.
constexpr int kOpenHandBetas = 10;

/// What β_k of the open hand changes; β ~ N(0,1) spans adult hands (one standard deviation
/// per unit; see docs/HAND.md for the spreads).
extern const std::array<const char*, kOpenHandBetas> kOpenHandBetaNames;

/// Settings of the generator. The defaults make the shipped assets/hands/open_*.npz.
struct OpenHandOptions {
  std::string side = "right";    ///< "right" or "left" (the mirror image of the right hand)
  float hand_length = 0.185f;    ///< wrist crease to middle fingertip, metres (adult mean)
  float grid_spacing = 0.0015f;  ///< marching-cubes sample spacing, metres
  int target_vertices = 2000;    ///< vertex budget of the simplified mesh (1,000–3,000)
};

/// Generates the open hand: skeleton from anthropometry, implicit surface meshed by marching
/// cubes and simplified, skinning weights, joint regressor, 10 shape components, zero pose
/// blend shapes, joint limits, tip vertices. Deterministic: equal options give equal bytes.
/// Throws gears::Error on bad options (unknown side, vertex budget outside 1,000–3,000).
HandModel make_open_hand(const OpenHandOptions& options = {});

/// The generator's own skeleton for shape β (before any regression): 16 by 3 joints in
/// DESIGN §3 order, rest pose, of the side in `options`. Linear in β: it is what
/// model.J_regressor · (v_template + shapedirs·β) approximates.
Points open_hand_joints(const OpenHandOptions& options, const Eigen::VectorXf& betas);

/// Anatomical axes of skinned joint `joint` (1–15) in the rest frame, as columns: flexion,
/// abduction, twist. A local rotation θ_j = angle · axis (axis-angle, pose_hand's convention)
/// with a positive angle flexes, spreads or twists. Right hand: fingers flex about +z,
/// spread about +y (towards the thumb), twist about x; left hand: the mirror images
/// (x, −y, −z components). The thumb's axes follow its own bones.
Mat3 open_hand_joint_axes(const OpenHandOptions& options, int joint);

/// One tapered capsule of the implicit surface in the rest pose (β = 0): the points within
/// radius lerp(ra, rb, t) of the segment a + t (b − a), t ∈ [0,1]. Bone `joint` (1–15) is
/// moved by that skinned joint.
struct OpenHandBone {
  int joint = 0;
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  float ra = 0.0f;
  float rb = 0.0f;
};

/// The 15 finger and thumb capsules of the open hand (rest pose, β = 0), in joint order 1–15.
std::vector<OpenHandBone> open_hand_bones(const OpenHandOptions& options = {});

}  // namespace gears
