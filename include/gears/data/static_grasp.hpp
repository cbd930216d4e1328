/// @file
/// @brief A static grasp: hand parameters holding an object at rest in the object's template
/// frame, with its quality figures. What ObMan provides and gears synthesises itself.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gears/core/types.hpp"

namespace gears {

/// Bits of StaticGrasp::contact_fingers, in the hand file's tip order.
enum FingerBit : uint8_t {
  kThumbBit = 1,
  kIndexBit = 2,
  kMiddleBit = 4,
  kRingBit = 8,
  kPinkyBit = 16,
};

/// A grasp of one object; hand keys follow DESIGN §4 (vertices = LBS(β, θ) + transl), all in
/// the object's template frame.
struct StaticGrasp {
  std::string object;          ///< object name (dataset.json key)
  std::string side = "right";  ///< "right" or "left"
  Eigen::VectorXf betas;       ///< #S hand shape
  Vec3 orient = Vec3::Zero();  ///< global orientation (axis-angle) about the shaped wrist
  Eigen::VectorXf pose;        ///< 45 local joint rotations (axis-angle), MANO order
  Vec3 transl = Vec3::Zero();  ///< translation

  // Quality, measured on the final hand mesh (DESIGN §6 definitions).
  float penetration_depth = 0;    ///< m, deepest hand vertex inside the object
  float intersection_volume = 0;  ///< m³, voxel volume inside both
  uint8_t contact_fingers = 0;    ///< FingerBit set: fingers with a vertex within 2 mm
  float stability = 0;            ///< grasp-stability residual (lower is better)
  std::string type;               ///< e.g. "power" or "precision"

  int num_contact_fingers() const;
  bool thumb_in_contact() const { return (contact_fingers & kThumbBit) != 0; }
};

}  // namespace gears
