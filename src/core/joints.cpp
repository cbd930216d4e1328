/// @file
/// @brief Joint names of the gears joint order.
#include "gears/core/joints.hpp"

namespace gears {

const std::array<const char*, kNumJoints> kJointNames = {
    "wrist",  "index1", "index2",    "index3",    "middle1",    "middle2",  "middle3",
    "pinky1", "pinky2", "pinky3",    "ring1",     "ring2",      "ring3",    "thumb1",
    "thumb2", "thumb3", "thumb_tip", "index_tip", "middle_tip", "ring_tip", "pinky_tip"};

}  // namespace gears
