/// @file
/// @brief Learning-rate schedule of the authors' code: cosine annealing with warm restarts
/// (SGDR, Loshchilov & Hutter 2017), period T0 epochs, from lr_max down to lr_min.
#pragma once

namespace gears {

/// lr at fractional epoch `epoch` (≥ 0): lr_min + ½(lr_max − lr_min)(1 + cos(π·(epoch mod T0)/T0)).
double cosine_warm_restart_lr(double epoch, double lr_max, double lr_min, double t0_epochs);

}  // namespace gears
