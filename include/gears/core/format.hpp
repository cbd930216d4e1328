/// @file
/// @brief Numbers as text for messages and reports: a fixed count of decimals.
#pragma once

#include <string>

namespace gears {

/// `v` with `digits` decimals ("1.75" for fixed(1.753859, 2)); "nan" and "inf" as printf has them.
std::string fixed(double v, int digits);

}  // namespace gears
