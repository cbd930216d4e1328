/// @file
/// @brief ModelConfig: every size, switch and hyper-parameter of the GEARS networks, their
/// sensors and their training, read from JSON (keys and defaults in docs/CONFIG.md).
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "gears/sensors/sensor_config.hpp"

namespace gears {

/// JointInitNet (Eq. 1–2): PointNet object encoder ⊕ trajectory → MLP → 20 joints.
struct JointInitConfig {
  std::vector<int> encoder_hidden{64,
                                  128};  ///< point-wise widths (LayerNorm, ReLU) before max-pool
  int object_feature = 64;               ///< Linear after the max-pool
  std::vector<int> head_hidden{128, 256, 128};  ///< head MLP hidden widths
  double dropout = 0.1;
};

/// LocalPointNet f_feat (shared by all joints) and the joint embedding g_embed (Eq. 7).
struct LocalNetConfig {
  std::vector<int> hidden{64, 128, 128};  ///< point-wise widths over (xyz, normal, mask)
  int out = 128;                          ///< Linear after the masked pool
  std::string pool = "mean";  ///< masked pool over a joint's points: "mean" (authors' code), "max"
  std::vector<int> embed_hidden{64};  ///< g_embed hidden widths
  int embed_out = 128;                ///< g_embed output width
};

/// JointDisplacementNet (Eq. 8–11): interleaved temporal / spatial blocks.
struct DisplacementConfig {
  bool enabled = true;              ///< false: the "no displacement network" ablation (init only)
  std::string mixer = "attention";  ///< "attention" or "fc" (Table 3: attention → FC layers)
  int blocks = 2;                   ///< each block = temporal (MHA+FFN) then spatial (MHA+FFN)
  int heads = 4;
  int ffn = 512;
  double dropout = 0.1;
  /// Not in the paper: every joint's token also gets its frame's JointInitNet input (object
  /// feature ⊕ trajectory feature, detached), through a Linear added to X, so the refinement
  /// sees the object beyond the joint-local balls.
  bool frame_context = false;
};

/// Training hyper-parameters (DESIGN §5); read by the trainer, carried with the model.
struct TrainConfig {
  int window = 30;  ///< frames per training window
  int stride = 15;  ///< frames between window starts
  int batch = 16;   ///< windows per batch
  double lr = 5e-4;
  double lr_min = 5e-5;
  int t0_epochs = 50;  ///< cosine warm restart period
  int epochs = 500;
  double weight_decay = 0.0;
  double init_weight = 0.5;  ///< loss = init_weight·L_init + disp_weight·L_disp (Eq. 2, 12)
  double disp_weight = 0.5;
  /// Norm of L_disp: "squared" is Eq. 12, the mean of ‖j_disp + d − j_gt‖²; "distance" is the
  /// mean of ‖j_disp + d − j_gt‖, the MPJPE itself, which weighs a joint the refinement cannot
  /// place (a finger the JointInitNet put on another part of the object) linearly instead of
  /// quadratically. L_init stays Eq. 2.
  std::string disp_loss = "squared";
  /// σ (m) of Gaussian noise added to the JointInitNet's (detached) joints before IK, sensing
  /// and the displacement net, in training only: the net then also learns to correct errors
  /// larger than the JointInitNet makes on its own training data, as it does on unseen
  /// objects. 0: the paper's training.
  double init_noise = 0.0;
  /// Largest σ (rad) of the finger bends (train/finger_bending.hpp) applied to the
  /// JointInitNet's detached joints before IK, sensing and the displacement net, in training
  /// only: each window draws σ uniformly in [0, init_bend], then one bend per joint from
  /// N(0, σ²) per axis, the same in all its frames. 0: the paper's training.
  double init_bend = 0.0;
  /// Passes of the displacement stage unrolled in training (not in the paper): pass k refines
  /// pass k−1's joints (detached; IK and sensing run again on them) and L_disp is the mean over
  /// the passes. Must equal inference.refine_iterations, so the model refines at inference as
  /// often as it learnt to. 1: the paper's training.
  int refine_passes = 1;
  std::uint64_t seed = 0;
};

/// Training data switches.
struct DataConfig {
  bool use_synthetic = true;  ///< false: the "no synthetic sequences" ablation
};

/// Inference switches.
struct InferenceConfig {
  int refine_iterations = 1;  ///< > 1: the "iterative refinement" ablation (refined fed back)
};

/// The whole configuration a checkpoint is built from.
struct ModelConfig {
  std::string name = "paper";
  std::string device = "cpu";  ///< "cpu" or "cuda" (or "cuda:N")
  CubeSensorConfig cube;
  TrajectoryConfig trajectory;
  LocalSensorConfig local;
  RaySensorConfig rays;
  JointInitConfig joint_init;
  LocalNetConfig local_net;
  DisplacementConfig displacement;
  TrainConfig train;
  DataConfig data;
  InferenceConfig inference;

  /// Transformer width d = local_net.out + local_net.embed_out (X = concat(f, e)).
  int d_model() const { return local_net.out + local_net.embed_out; }
  /// True when the joint-local features are used (r > 0).
  bool use_local_features() const { return local.radius > 0.0; }
  bool use_ray_sensor() const { return rays.directions > 0; }
};

/// Parses a configuration; absent keys keep their defaults. Throws gears::Error naming the key
/// path (e.g. "model.displacement.heads") and the expected type on a bad value or unknown key.
/// `source` names the file in messages.
ModelConfig model_config_from_json(const nlohmann::json& j, const std::string& source = "config");
/// Every key with its value (a complete file: parsing it gives the same config back).
nlohmann::json model_config_to_json(const ModelConfig& c);
/// Reads and parses a JSON file; throws gears::Error on a missing file or bad JSON.
ModelConfig load_model_config(const std::string& path);
/// Checks value ranges and consistency (d divisible by heads, odd trajectory samples, …).
void validate(const ModelConfig& c, const std::string& source = "config");

}  // namespace gears
