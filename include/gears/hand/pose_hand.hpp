/// @file
/// @brief Posing one hand with Eigen: linear blend skinning in MANO's convention.
#pragma once

#include <array>

#include "gears/core/types.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// 16 axis-angle rotations: row 0 the global orientation about the shaped wrist joint,
/// rows 1–15 the local joint rotations in MANO order (index, middle, pinky, ring, thumb).
using HandTheta = Eigen::Matrix<float, kNumSkinJoints, 3, Eigen::RowMajor>;

/// Parameters of one posed hand (MANO/smplx: vertices = LBS(β, θ) + transl).
struct HandPose {
  Eigen::VectorXf betas;                ///< #S' ≤ #S shape coefficients; empty means zero shape
  HandTheta theta = HandTheta::Zero();  ///< 16 by 3 axis-angle
  Vec3 transl = Vec3::Zero();           ///< added to every vertex and joint
};

/// One frame of DESIGN §4's hand keys as a HandPose: `orient` the global axis-angle, `pose45`
/// the 15 local rotations (MANO order, three each), `transl` the translation.
HandPose make_hand_pose(const Eigen::VectorXf& betas, const Vec3& orient,
                        const Eigen::Ref<const Eigen::VectorXf>& pose45, const Vec3& transl);

/// A posed hand: the parameters' cached outputs.
struct PosedHand {
  Points verts;   ///< #V by 3
  Points joints;  ///< 21 by 3, DESIGN §3 order (16 skinned joints, then the 5 tips)
  /// World frame of each skinned joint: rotation = accumulated joint rotations, translation
  /// = the posed joint position (transl included). Equals the IK template frames T_k.
  std::array<Mat4, kNumSkinJoints> transforms;
};

/// Shaped rest vertices v_template + shapedirs·β, #V by 3.
Points shaped_vertices(const HandModel& model, const Eigen::VectorXf& betas);
/// Shaped rest skeleton, 21 by 3: the 16 regressed joints and the 5 shaped tip vertices
/// (DESIGN §3 order). This is the template {j̄_k} of paper Eq. 3.
Points rest_skeleton(const HandModel& model, const Eigen::VectorXf& betas);

/// MANO's pose feature: (R_k − I) flattened row-major for the 15 local joints, 135 values.
Eigen::VectorXf pose_feature(const std::array<Mat3, kNumSkinJoints>& rotations);

/// Poses one hand: shape blend, pose blend on (R − I) features, forward kinematics of the
/// shaped rest joints, linear blend skinning, then translation. Throws gears::Error when β
/// has more entries than the model has shape components.
PosedHand pose_hand(const HandModel& model, const HandPose& pose);

/// A hand motion of T frames, world frame.
struct HandMotion {
  MatrixXfR joints;  ///< #T by 63: 21 joints (DESIGN §3 order)
  MatrixXfR verts;   ///< #T by 3V: mesh vertices (faces: the hand model's)
  /// Stores one posed hand in row t (the rows must exist).
  void set_frame(int t, const PosedHand& posed);
};

/// Poses the hand per frame from DESIGN §4's hand keys (betas #S, orient #T by 3, pose #T by
/// 45, transl #T by 3) into joints and vertices. Throws gears::Error when the rows differ.
HandMotion pose_hand_motion(const HandModel& model, const Eigen::VectorXf& betas,
                            const Points& orient, const MatrixXfR& pose, const Points& transl);

}  // namespace gears
