/// @file
/// @brief A sequence's hand as BVH motion capture (`gears export SEQ.npz -o OUT.bvh`): the
/// skeleton and its rotations per frame, which animation tools without glTF import natively.
#pragma once

#include <string>

#include "gears/core/sequence.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// BVH text of the hand of `seq` (its hand_betas, hand_orient, hand_pose, hand_transl) on
/// `model`: the 16 joints in MANO's tree with the shaped rest offsets, an End Site at each
/// fingertip, the wrist's position and every joint's rotation per frame. Y up (gears' +z
/// becomes +y, as in the .glb), centimetres, Euler angles in degrees in the channel order
/// Z X Y (R = Rz Rx Ry, the order BVH files from motion capture mostly use). Throws
/// gears::Error when `seq` has no hand pose.
std::string hand_bvh(const HandModel& model, const Sequence& seq);

}  // namespace gears
