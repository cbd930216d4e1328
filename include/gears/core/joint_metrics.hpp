/// @file
/// @brief Error and smoothness of joint sequences (DESIGN §6): MPJPE and jitter.
#pragma once

#include "gears/core/types.hpp"

namespace gears {

/// Mean per-joint position error (m): mean Euclidean distance over all joints and frames of
/// two #T by 3J joint sequences (J joints flattened per frame).
double mpjpe(const MatrixXfR& pred, const MatrixXfR& gt);

/// Jitter (m/frame²): mean norm of the second difference ‖j^{t+1} − 2j^t + j^{t−1}‖ over joints
/// and frames 1..T−2 of a #T by 3J sequence; 0 for fewer than 3 frames.
double jitter(const MatrixXfR& joints);

}  // namespace gears
