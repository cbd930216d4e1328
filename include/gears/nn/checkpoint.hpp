/// @file
/// @brief Model checkpoints: one file with the weights, the JSON config the model was built
/// with and a free-form JSON metadata blob (training data summary, step, …), DESIGN §4.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "gears/nn/config.hpp"
#include "gears/nn/gears_model.hpp"

namespace gears {

/// Archive entries of a checkpoint (format version 1): an int64 format tag, the config and the
/// metadata as UTF-8 JSON bytes in uint8 tensors, and the weights as a nested archive.
inline constexpr std::int64_t kCheckpointFormat = 2;  ///< 2: network units (gears_model.cpp)
inline constexpr const char* kCheckpointFormatKey = "gears_checkpoint_format";
inline constexpr const char* kCheckpointConfigKey = "gears_config_json";
inline constexpr const char* kCheckpointMetaKey = "gears_meta_json";
inline constexpr const char* kCheckpointModelKey = "model";

/// A loaded checkpoint.
struct Checkpoint {
  GearsModel model{nullptr};  ///< built from config, weights loaded, in eval mode
  ModelConfig config;
  nlohmann::json meta;
};

/// Writes model weights + config + meta to path atomically (temporary file, then rename).
/// Throws gears::Error when the file cannot be written.
void save_checkpoint(const std::string& path, GearsModel& model, const ModelConfig& config,
                     const nlohmann::json& meta = nlohmann::json::object());

/// Reads a checkpoint, builds the model from its stored config and loads the weights onto
/// `device` (default: the stored config's device). Throws gears::Error on a missing file, a
/// file that is not a gears checkpoint, or weights that do not fit the stored config.
Checkpoint load_checkpoint(const std::string& path,
                           const std::optional<std::string>& device = std::nullopt);

/// The shipped model's file, assets_dir() + "/models/gears-cpu-small.ckpt" (scripts/train-default
/// makes it); it may not exist.
std::string shipped_model_path();

/// shipped_model_path() when the file exists; else throws gears::Error that names `command`
/// and says how to get a model (--model CKPT, gears train, scripts/train-default).
std::string shipped_model(const std::string& command);

/// The checkpoint's weights in a model built from `config`, which must build the same networks
/// and sensors (check_same_architecture); for settings read at run time, such as the
/// iterative-refinement ablation's inference.refine_iterations (paper Table 3).
Checkpoint with_config(const Checkpoint& checkpoint, const ModelConfig& config);

/// Throws gears::Error naming the first key where the two configs build different networks or
/// sensors ("sensors.*", "model.*"); training, data and inference keys may differ.
void check_same_architecture(const ModelConfig& a, const ModelConfig& b,
                             const std::string& what = "checkpoint");

}  // namespace gears
