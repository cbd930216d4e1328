/// @file
/// @brief Checkpoints: a torch archive with the weights (sub-archive "model"), the config and
/// the metadata as UTF-8 bytes in uint8 tensors, and a format tag.
#include "gears/nn/checkpoint.hpp"

#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "gears/core/error.hpp"
#include "gears/core/paths.hpp"

namespace gears {
namespace {

constexpr std::int64_t kFormatVersion = kCheckpointFormat;
constexpr const char* kFormatKey = kCheckpointFormatKey;
constexpr const char* kConfigKey = kCheckpointConfigKey;
constexpr const char* kMetaKey = kCheckpointMetaKey;
constexpr const char* kModelKey = kCheckpointModelKey;

torch::Tensor bytes_tensor(const std::string& s) {
  torch::Tensor t = torch::empty({static_cast<std::int64_t>(s.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<std::uint8_t>(), s.data(), s.size());
  return t;
}

std::string tensor_bytes(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU).to(torch::kUInt8).contiguous();
  return std::string(reinterpret_cast<const char*>(c.data_ptr<std::uint8_t>()),
                     static_cast<std::size_t>(c.numel()));
}

/// First differing key path of two JSON values, or "" when equal.
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b,
                             const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string p = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return p;
      std::string d = first_difference(*it, b.at(it.key()), p);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) return path.empty() ? it.key() : path + "." + it.key();
    return "";
  }
  return a == b ? "" : path;
}

}  // namespace

void check_same_architecture(const ModelConfig& a, const ModelConfig& b, const std::string& what) {
  const nlohmann::json ja = model_config_to_json(a), jb = model_config_to_json(b);
  auto at = [](const nlohmann::json& j, const std::string& dotted) -> std::string {
    std::string ptr = "/" + dotted;
    for (char& ch : ptr)
      if (ch == '.') ch = '/';
    const nlohmann::json::json_pointer p(ptr);
    return j.contains(p) ? j.at(p).dump() : "absent";
  };
  for (const char* section : {"sensors", "model"}) {
    const std::string d = first_difference(ja.at(section), jb.at(section), section);
    GEARS_CHECK(d.empty(), what, ": config mismatch at '", d, "' (", at(ja, d), " vs ", at(jb, d),
                "); the network and sensors must match the checkpoint's");
  }
}

void save_checkpoint(const std::string& path, GearsModel& model, const ModelConfig& config,
                     const nlohmann::json& meta) {
  TORCH_CHECK(model, "save_checkpoint: empty model");
  check_same_architecture(model->config(), config, path);
  torch::serialize::OutputArchive archive;
  archive.write(kFormatKey, torch::tensor({kFormatVersion}, torch::kInt64));
  archive.write(kConfigKey, bytes_tensor(model_config_to_json(config).dump()));
  archive.write(kMetaKey, bytes_tensor(meta.dump()));
  torch::serialize::OutputArchive weights;
  model->save(weights);
  archive.write(kModelKey, weights);

  const std::filesystem::path target(path);
  const std::filesystem::path tmp =
      target.string() + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  try {
    archive.save_to(tmp.string());
  } catch (const c10::Error& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    GEARS_FAIL(path, ": cannot write the checkpoint (", e.what_without_backtrace(), ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    GEARS_FAIL(path, ": cannot move the checkpoint into place (", ec.message(), ")");
  }
}

std::string shipped_model_path() {
  return assets_dir() + "/models/gears-cpu-small.ckpt";
}

std::string shipped_model(const std::string& command) {
  const std::string p = shipped_model_path();
  GEARS_CHECK(std::filesystem::exists(p), command, ": no shipped model at ", p,
              "; pass --model CKPT (train one with `gears train` or scripts/train-default)");
  return p;
}

Checkpoint load_checkpoint(const std::string& path, const std::optional<std::string>& device) {
  GEARS_CHECK(std::filesystem::is_regular_file(path), path,
              ": no such checkpoint file (train one with `gears train`, or check the path)");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path, torch::Device(torch::kCPU));
  } catch (const c10::Error& e) {
    GEARS_FAIL(path,
               ": not a gears checkpoint (not a LibTorch archive: ", e.what_without_backtrace(),
               ")");
  }
  torch::Tensor format, config_bytes, meta_bytes;
  GEARS_CHECK(archive.try_read(kFormatKey, format) && format.numel() == 1, path,
              ": not a gears checkpoint (no '", kFormatKey, "' entry)");
  GEARS_CHECK(format.item<std::int64_t>() == kFormatVersion, path, ": checkpoint format ",
              format.item<std::int64_t>(), " is not supported (this build reads ", kFormatVersion,
              "; format 1 predates the network units of gears_model.cpp): retrain it with "
              "this build");
  GEARS_CHECK(archive.try_read(kConfigKey, config_bytes), path,
              ": not a gears checkpoint (no stored config)");
  Checkpoint ck;
  nlohmann::json cj;
  try {
    cj = nlohmann::json::parse(tensor_bytes(config_bytes));
    if (archive.try_read(kMetaKey, meta_bytes))
      ck.meta = nlohmann::json::parse(tensor_bytes(meta_bytes));
  } catch (const nlohmann::json::exception& e) {
    GEARS_FAIL(path, ": corrupt checkpoint (stored JSON does not parse: ", e.what(), ")");
  }
  ck.config = model_config_from_json(cj, path + " (stored config)");
  if (device) ck.config.device = *device;
  ck.model = GearsModel(ck.config);
  torch::serialize::InputArchive weights;
  GEARS_CHECK(archive.try_read(kModelKey, weights), path, ": checkpoint holds no weights");
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const auto& p : ck.model->named_parameters())
    expected.emplace_back(p.key(), p.value().sizes().vec());
  try {
    ck.model->load(weights);
  } catch (const c10::Error& e) {
    GEARS_FAIL(path,
               ": config mismatch: the stored weights do not fit the network built from "
               "the stored config (",
               e.what_without_backtrace(), ")");
  }
  // Module::load replaces tensors without comparing shapes; compare them here.
  for (const auto& [name, shape] : expected) {
    const torch::Tensor* p = ck.model->named_parameters().find(name);
    GEARS_CHECK(p && p->sizes().vec() == shape, path, ": config mismatch: parameter '", name,
                "' has shape ", p ? p->sizes() : torch::IntArrayRef{}, " in the file but ",
                torch::IntArrayRef(shape), " in the network built from the stored config");
  }
  ck.model->to(parse_device(ck.config.device));
  ck.model->eval();
  return ck;
}

Checkpoint with_config(const Checkpoint& checkpoint, const ModelConfig& config) {
  check_same_architecture(checkpoint.config, config, "with_config");
  Checkpoint out;
  out.config = config;
  out.meta = checkpoint.meta;
  out.model = GearsModel(config);
  torch::NoGradGuard no_grad;
  const auto params = checkpoint.model->named_parameters();
  for (auto& p : out.model->named_parameters()) p.value().copy_(params[p.key()]);
  const auto buffers = checkpoint.model->named_buffers();
  for (auto& b : out.model->named_buffers()) b.value().copy_(buffers[b.key()]);
  const auto first = checkpoint.model->parameters();
  if (!first.empty()) out.model->to(first.front().device());
  out.model->eval();
  return out;
}

}  // namespace gears
