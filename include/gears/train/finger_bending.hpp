/// @file
/// @brief Bent fingers: a structured perturbation of initial joints for training the
/// displacement net (not in the paper).
#pragma once

#include "gears/core/types.hpp"

namespace gears {

/// Per joint, the axis-angle (rad) each finger bends by at that joint: row k rotates every
/// joint distal to k about joint k. Rows of the wrist and of the tips are ignored.
using FingerBends = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// `joints` (21×3, DESIGN §3 order, any frame) with every finger bent by `bends` (21×3), from
/// the knuckle nearest the wrist to the tip, each rotation about the joint's bent position.
/// Bone lengths, the wrist and the first joint of every finger stay as they are: the errors
/// look like the JointInitNet's on unseen objects (a finger curled too far, or not enough),
/// not like independent noise per joint.
Points bend_fingers(const Points& joints, const FingerBends& bends);

}  // namespace gears
