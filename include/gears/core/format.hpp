/// @file
/// @brief Text for messages and reports: numbers with a fixed count of decimals, and the
/// nearest valid name for a misspelt one.
#pragma once

#include <string>
#include <vector>

namespace gears {

/// `v` with `digits` decimals ("1.75" for fixed(1.753859, 2)); "nan" and "inf" as printf has them.
std::string fixed(double v, int digits);

/// The candidate nearest to `name` by edit distance (insertions, deletions, substitutions and
/// swaps of neighbours, case ignored), if it is within a third of the name's length (at least
/// one edit); else "". The first candidate wins a tie.
std::string nearest_spelling(const std::string& name, const std::vector<std::string>& candidates);

/// " (did you mean 'X'?)" for the nearest_spelling X, or "" when there is none.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace gears
