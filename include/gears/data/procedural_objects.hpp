/// @file
/// @brief Procedural, seedable household-like objects: primitives and composites (a mug, a
/// bottle, a hammer, a pan), sized by their largest extent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gears/data/implicit_shape.hpp"

namespace gears {

enum class ObjectKind {
  kBox,
  kSphere,
  kCylinder,
  kCapsule,
  kEllipsoid,
  kTorus,
  kCone,
  kSuperquadric,
  kMug,
  kBottle,
  kHammer,
  kPan,
};

/// Every kind, in enum order.
const std::vector<ObjectKind>& all_object_kinds();
/// "box", "sphere", …, "pan".
std::string object_kind_name(ObjectKind kind);
/// Inverse of object_kind_name; gears::Error listing the valid names otherwise.
ObjectKind parse_object_kind(const std::string& name);

/// A random object of `kind` whose largest extent is `size` metres (2–30 cm sensible),
/// proportions drawn from `seed`. The shape rests on z = 0, centred in x and y.
ImplicitShape make_object_shape(ObjectKind kind, double size, uint64_t seed);

}  // namespace gears
