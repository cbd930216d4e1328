/// @file
/// @brief The GEARS training loop (paper Eq. 2 and 12, DESIGN §5): windows in batches, Adam
/// with cosine warm restarts, validation MPJPE each epoch, best and last checkpoints, exact
/// resume, CSV log and loss curve in the run folder, optional data parallel over ranks.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gears/nn/config.hpp"
#include "gears/nn/gears_model.hpp"
#include "gears/train/distributed.hpp"
#include "gears/train/training_data.hpp"
#include "gears/train/training_log.hpp"

namespace gears {

struct TrainOptions {
  std::string run_dir;          ///< checkpoints, state, log.csv, loss.svg
  bool resume = false;          ///< continue from run_dir/state.pt
  int epochs = -1;              ///< override config.train.epochs when ≥ 0
  int max_batches = -1;         ///< per epoch, for smoke runs and tests (< 0: all)
  int threads = 0;              ///< torch threads (0: all cores)
  std::string dataset_summary;  ///< stored in checkpoint metadata
  /// Cross-fitted initial joints for the displacement stage (empty: the model's own). Entry k
  /// is a checkpoint whose JointInitNet never saw the objects of fold k (object_fold; `gears
  /// train --hold-out-fold k/K`); a training window of such an object is refined from that
  /// model's joints. They err on it as the trained model's own JointInitNet errs on unseen
  /// objects, while its own joints on its own training objects are far better, so the
  /// displacement stage learns the corrections it will have to make. Each must share the
  /// model's cube and trajectory sensors.
  std::vector<std::string> heldout_init;
  /// A checkpoint whose weights start the run (fine-tuning; empty: fresh weights from the
  /// seed). It must build the same networks as the config (check_same_architecture); the
  /// schedule, epochs and optimiser start anew. Ignored when resuming (state.pt has them).
  std::string init_from;
  /// Keeps the JointInitNet's weights as they are (as init_from gave them): only the
  /// displacement stage trains, on the joints of a JointInitNet that no longer moves; L_init
  /// is still reported. Needs the displacement stage.
  bool freeze_init = false;
  DistributedOptions distributed;
  /// Called after every optimiser step with (epoch, step, loss); for tests.
  std::function<void(int, long long, double)> on_step;
};

/// Validation figures of one pass.
struct ValidationResult {
  double init_mpjpe = 0;     ///< m, JointInitNet joints
  double refined_mpjpe = 0;  ///< m, after the JointDisplacementNet
  int windows = 0;
};

class Trainer {
 public:
  /// The rest skeleton the IK aligns to (the default hand's mean shape): [21,3].
  Trainer(const ModelConfig& config, TrainingSet train, TrainingSet val,
          const torch::Tensor& rest_skeleton, TrainOptions options);
  ~Trainer();

  /// Trains until the configured number of epochs; returns the epoch records.
  std::vector<EpochRecord> run();
  /// One epoch over the training windows (this rank's share of every batch).
  EpochRecord train_epoch(int epoch);
  /// MPJPE over the validation windows (eval mode, no gradients).
  ValidationResult validate();

  GearsModel& model() { return m_model; }
  int start_epoch() const { return m_start_epoch; }
  long long step() const { return m_step; }

 private:
  struct Batch;
  Batch make_batch(const TrainingSet& set, const std::vector<WindowRef>& refs, uint64_t seed) const;
  void load_heldout_models();
  /// TrainOptions::init_from's weights into the model.
  void load_initial_weights();
  /// The parameters the optimiser updates (all, or all but the JointInitNet's when frozen).
  std::vector<torch::Tensor> trained_parameters();
  /// Per window, the initial joints of the held-out model of its object's fold: [B,T,21,3].
  torch::Tensor heldout_init(const Batch& batch) const;
  void save_state(int next_epoch) const;
  void load_state();

  ModelConfig m_config;
  TrainingSet m_train, m_val;
  torch::Tensor m_rest_skeleton;
  TrainOptions m_options;
  GearsModel m_model{nullptr};
  std::vector<GearsModel> m_heldout;  ///< TrainOptions::heldout_init, in eval mode
  std::unique_ptr<torch::optim::Adam> m_optimizer;
  std::unique_ptr<Distributed> m_dist;
  std::vector<EpochRecord> m_records;
  int m_start_epoch = 0;
  long long m_step = 0;
  double m_best_val = 1e300;
};

}  // namespace gears
