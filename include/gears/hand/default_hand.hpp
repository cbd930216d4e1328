/// @file
/// @brief The hand every command uses unless told otherwise: the shipped open hand.
#pragma once

#include <string>

#include "gears/hand/hand_model.hpp"

namespace gears {

/// Loads `path` when given, else the shipped open hand of `side` (assets/hands/open_<side>.npz).
/// A file of the other side is mirrored, so the result is always of `side`.
HandModel load_hand_or_default(const std::string& path, const std::string& side = "right");

}  // namespace gears
