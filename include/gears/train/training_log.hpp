/// @file
/// @brief The training log of a run folder: a CSV of per-epoch figures and an SVG picture of
/// the loss curves, both rewritten atomically so a killed run leaves them whole.
#pragma once

#include <string>
#include <vector>

namespace gears {

/// One row of the log.
struct EpochRecord {
  int epoch = 0;
  long long step = 0;
  double lr = 0;
  double train_loss = 0;
  double train_init_mpjpe = 0;  ///< m
  double train_mpjpe = 0;       ///< m, refined joints
  double val_init_mpjpe = 0;    ///< m
  double val_mpjpe = 0;         ///< m
  double windows_per_second = 0;
  double seconds = 0;  ///< wall time of the epoch
  /// Of `seconds`: waiting for the background batch (cube + trajectory sensors) and the
  /// joint-local sensing between the two network halves (IK + ball queries); the rest is
  /// the networks and the optimiser. Not stored in the CSV.
  double sensor_wait_seconds = 0, local_sensing_seconds = 0;
};

/// Writes records as CSV with a header row (atomically).
void write_training_csv(const std::string& path, const std::vector<EpochRecord>& records);
/// Reads a CSV written by write_training_csv (for --resume).
std::vector<EpochRecord> read_training_csv(const std::string& path);
/// Draws train loss and validation MPJPE per epoch (log scale) as a standalone SVG.
void write_loss_curve_svg(const std::string& path, const std::vector<EpochRecord>& records);

}  // namespace gears
