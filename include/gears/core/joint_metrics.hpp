/// @file
/// @brief Error and smoothness of joint sequences (DESIGN §6): MPJPE and jitter.
#pragma once

#include <vector>

#include "gears/core/types.hpp"

namespace gears {

/// Per-joint position error (m): for each of the J joints of two #T by 3J sequences, the mean
/// Euclidean distance over the frames (all zeros when T = 0).
std::vector<double> per_joint_error(const MatrixXfR& pred, const MatrixXfR& gt);

/// Mean per-joint position error (m): mean Euclidean distance over all joints and frames of
/// two #T by 3J joint sequences (J joints flattened per frame): the mean of per_joint_error.
double mpjpe(const MatrixXfR& pred, const MatrixXfR& gt);
/// MPJPE from per-joint errors (any unit): their mean; 0 for none.
double mpjpe_of(const std::vector<double>& joint_error);

/// Jitter (m/frame²): mean norm of the second difference ‖j^{t+1} − 2j^t + j^{t−1}‖ over joints
/// and frames 1..T−2 of a #T by 3J sequence; 0 for fewer than 3 frames.
double jitter(const MatrixXfR& joints);

}  // namespace gears
