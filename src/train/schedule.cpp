/// @file
/// @brief Cosine annealing with warm restarts.
#include "gears/train/schedule.hpp"

#include <cmath>

namespace gears {

double cosine_warm_restart_lr(double epoch, double lr_max, double lr_min, double t0_epochs) {
  const double phase = std::fmod(std::max(epoch, 0.0), t0_epochs) / t0_epochs;
  return lr_min + 0.5 * (lr_max - lr_min) * (1.0 + std::cos(M_PI * phase));
}

}  // namespace gears
