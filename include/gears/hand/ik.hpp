/// @file
/// @brief Analytic inverse kinematics from 21 joint positions (paper Eq. 3–4), one frame.
#pragma once

#include <array>

#include "gears/core/types.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

/// The wrist-to-knuckle bones whose Kabsch fit gives the global rotation.
constexpr std::array<int, kNumFingers> kKnuckleJoints = {1, 4, 7, 10, 13};

/// Result of the analytic IK of one frame.
struct IkResult {
  /// Row 0: the global rotation (Kabsch over the 5 wrist→knuckle bones); rows 1–15: local
  /// rotations R_{k,pa(k)} in MANO order, each the minimal (zero-twist) rotation taking the
  /// template bone of joint k onto the target bone in the parent's frame (Eq. 3).
  std::array<Mat3, kNumSkinJoints> rotations;
  /// Template frames T_k (Eq. 4), 4×4 template → world, for all 21 joints: rotation = the
  /// product of the rotations along the chain, translation = the input joint position. A
  /// tip's frame is its parent's rotation at the tip position.
  std::array<Mat4, kNumJoints> frames;
  /// The rotations as axis-angle (16 by 3, the HandPose::theta layout).
  HandTheta theta() const;
};

/// The global rotation of Eq. 3: the Kabsch rotation R minimising Σ ‖R a_i − b_i‖² over the
/// wrist→knuckle bones, a_i of `rest`, b_i of `joints` (both at least 14 by 3, DESIGN §3 order:
/// the 16 skinned joints suffice). Throws gears::Error when the bones are collinear.
Mat3d palm_rotation(const Points& joints, const Points& rest, int frame = 0);

/// Solves the IK of one frame. `joints`: 21 by 3 target joints (DESIGN §3 order); `rest`:
/// 21 by 3 rest skeleton of the same hand (rest_skeleton(model, betas)). `frame` only names
/// the frame in error messages. Throws gears::Error naming the joint and frame for a
/// non-finite joint, a bone shorter than 1e-6 m (in either skeleton), or collinear palm bones.
IkResult solve_ik(const Points& joints, const Points& rest, int frame = 0);

/// The same pose on another hand shape: every bone keeps its posed direction and length
/// deviation and takes the other skeleton's rest offset, turned by its parent's template frame
/// (Eq. 4): j'_k = j'_pa + (j_k − j_pa) + G_pa (r'_k − r'_pa − (r_k − r_pa)), G_pa from
/// solve_ik(joints, rest_from). Exact for a hand posed with rest_from's shape whenever the shape
/// moves bones along themselves (lengths) or the palm rigidly; the identity when the two
/// skeletons are equal. Throws gears::Error as solve_ik does.
Points retarget_joints(const Points& joints, const Points& rest_from, const Points& rest_to,
                       int frame = 0);

/// Translation that places the IK pose's wrist on the target wrist: with theta from
/// solve_ik and the same β, pose_hand(...).joints.row(0) == joints.row(0).
Vec3 ik_translation(const Points& joints, const Points& rest);

}  // namespace gears
