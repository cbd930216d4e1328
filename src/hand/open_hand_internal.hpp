/// @file
/// @brief Internals of the open-hand generator shared by its source files: anthropometric
/// parameters, the skeleton they give, and the implicit surface.
#pragma once

#include <array>

#include "gears/core/joints.hpp"
#include "gears/hand/open_hand.hpp"

namespace gears::open_hand_detail {

/// Anthropometric parameters of one (right) hand. Every β_k moves exactly one of them.
struct Params {
  float length = 0.185f;     ///< hand length, metres
  float palm_width = 1.0f;   ///< scale of the knuckle spread (z)
  float palm_length = 1.0f;  ///< scale of the wrist-to-knuckle distance (x)
  std::array<float, kNumFingers> finger_length{1, 1, 1, 1,
                                               1};  ///< thumb, index, middle, ring, pinky
  float thickness = 1.0f;                           ///< scale of the finger and thumb radii
  float palm_thickness = 1.0f;                      ///< scale of the palm's thickness (y)
};

/// Parameters for shape β (missing entries are zero) around the options' hand length.
Params params_for(const OpenHandOptions& options, const Eigen::VectorXf& betas);

/// The palm: a rounded box, tapered in width, whose distal end follows the knuckle line.
struct Palm {
  float x_prox = 0;                  ///< proximal surface x (wrist side)
  float line_x0 = 0, line_dxdz = 0;  ///< distal surface at x = line_x0 + line_dxdz · z
  float half_width_prox = 0, half_width_dist = 0;
  float z_centre = 0, y_centre = 0;
  float half_thickness = 0;
};

/// Skeleton, capsules and palm of a right hand in the rest pose.
struct Skeleton {
  std::array<Vec3, kNumSkinJoints> joints;
  /// Capsule of bone j (1–15), moved by joint j; entry 0 unused (the palm is joint 0's).
  std::array<OpenHandBone, kNumSkinJoints> bones;
  Palm palm;
  Vec3 palm_scale = Vec3::Ones();  ///< per-axis scale of the palm about the wrist
};

Skeleton make_skeleton(const Params& p);

/// Signed distance (approximately Euclidean) to each part: entry 0 the palm, j the capsule
/// of bone j.
std::array<float, kNumSkinJoints> part_distances(const Skeleton& s, const Vec3& p);

/// The hand's implicit function: the palm smoothly united with the union of the capsules.
float hand_field(const Skeleton& s, const Vec3& p);

/// Columns: flexion, abduction and twist axes of joint j (1–15) of a right hand.
Mat3 joint_axes(const Skeleton& s, int j);

/// Joint j's skinned chain neighbours (parent and children among 0–15), including j.
bool chain_neighbours(int a, int b);

}  // namespace gears::open_hand_detail
