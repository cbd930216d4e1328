/// @file
/// @brief Checkpoints: exact round trip with config and metadata, and clear errors.
#include "gears/nn/checkpoint.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>

#include "gears/core/error.hpp"
#include "gears/io/file_info.hpp"
#include "gears/io/npz.hpp"
#include "reference.hpp"

using namespace gears;

namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "gears_nn_tests";
  std::filesystem::create_directories(dir);
  return (dir / (name + "." + std::to_string(::getpid()))).string();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Checkpoint, RoundTripReproducesOutputsExactly) {
  torch::manual_seed(9);
  ModelConfig c = test::tiny_config();
  c.displacement.mixer = "fc";
  c.inference.refine_iterations = 2;
  GearsModel model(c);
  // Perturb the weights so the defaults could not pass by chance.
  {
    torch::NoGradGuard g;
    for (auto& p : model->parameters()) p.add_(torch::randn_like(p) * 0.01);
  }
  model->eval();
  const nlohmann::json meta = {{"step", 1234}, {"data", {{"windows", 77}, {"name", "tiny"}}}};
  const std::string path = temp_path("round_trip.pt");
  save_checkpoint(path, model, c, meta);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp." + std::to_string(::getpid())));

  Checkpoint ck = load_checkpoint(path);
  EXPECT_EQ(model_config_to_json(ck.config), model_config_to_json(c));
  EXPECT_EQ(ck.meta, meta);
  EXPECT_FALSE(ck.model->is_training());

  const torch::Tensor cube = torch::randn({1, 3, c.cube.num_points, 6});
  const torch::Tensor traj = torch::randn({1, 3, c.trajectory.feature_dim()});
  LocalSensing s;
  s.points = test::random_local_points(1, 3, 21, c.local.max_points);
  s.rotations = test::random_rotations({1, 3, 21});
  s.origins = torch::randn({1, 3, 21, 3});
  torch::InferenceMode guard;
  const torch::Tensor a = model->refine_forward(s, model->init_forward(cube, traj));
  const torch::Tensor b = ck.model->refine_forward(s, ck.model->init_forward(cube, traj));
  EXPECT_TRUE(torch::equal(a, b));
  std::filesystem::remove(path);
}

// `gears info` reads a checkpoint's config and metadata from the archive's bytes alone.
TEST(Checkpoint, FileInfoReadsConfigAndMetaWithoutLibTorch) {
  ModelConfig c = test::tiny_config();
  c.name = "tiny-for-info";
  c.local.radius = 0.0175f;
  GearsModel model(c);
  const nlohmann::json meta = {{"step", 1234}, {"data", {{"windows", 77}}}};
  const std::string path = temp_path("info.ckpt");
  save_checkpoint(path, model, c, meta);
  const std::string info = describe_checkpoint(path);
  const auto has = [&](const std::string& part) { return info.find(part) != std::string::npos; };
  EXPECT_TRUE(has(": gears checkpoint, config 'tiny-for-info', ")) << info;
  EXPECT_TRUE(has("training:\n")) << info;
  EXPECT_TRUE(has("\n  step  1234\n")) << info;
  EXPECT_TRUE(has("\n  data.windows  77\n")) << info;
  const nlohmann::json j = model_config_to_json(c);
  EXPECT_TRUE(has("\n  sensors.local.radius  " + j["sensors"]["local"]["radius"].dump() + "\n"))
      << info;
  EXPECT_TRUE(has("\n  model.displacement.heads  " + std::to_string(c.displacement.heads) + "\n"))
      << info;
  std::filesystem::remove(path);

  // A zip that is not a checkpoint, and a file that is not a zip.
  const std::string other = temp_path("other.ckpt");
  Npz npz;
  npz.set_scalar("x", 1.0);
  npz.save(other);
  EXPECT_NE(error_of([&] { describe_checkpoint(other); }).find("is not a gears checkpoint"),
            std::string::npos);
  std::ofstream(other) << "not a zip";
  EXPECT_NE(error_of([&] { describe_checkpoint(other); }).find("cannot read as a gears checkpoint"),
            std::string::npos);
  std::filesystem::remove(other);
}

TEST(Checkpoint, ClearErrors) {
  EXPECT_NE(error_of([] { load_checkpoint("/nonexistent/model.pt"); }).find("no such checkpoint"),
            std::string::npos);

  const std::string junk = temp_path("junk.pt");
  std::ofstream(junk) << "this is not a checkpoint";
  EXPECT_NE(error_of([&] { load_checkpoint(junk); }).find("not a gears checkpoint"),
            std::string::npos);

  // A LibTorch archive without the gears entries.
  const std::string other = temp_path("other.pt");
  {
    torch::serialize::OutputArchive a;
    a.write("weights", torch::ones({3}));
    a.save_to(other);
  }
  EXPECT_NE(error_of([&] { load_checkpoint(other); }).find("not a gears checkpoint"),
            std::string::npos);

  // Weights of one config stored with another config.
  const ModelConfig small = test::tiny_config();
  ModelConfig wider = small;
  wider.local_net.hidden = {16, 48, 32};
  GearsModel model(small);
  const std::string mismatch = temp_path("mismatch.pt");
  {
    torch::serialize::OutputArchive a, w;
    a.write(kCheckpointFormatKey, torch::tensor({kCheckpointFormat}, torch::kInt64));
    const std::string js = model_config_to_json(wider).dump();
    a.write(kCheckpointConfigKey,
            torch::from_blob(const_cast<char*>(js.data()), {static_cast<std::int64_t>(js.size())},
                             torch::kUInt8)
                .clone());
    model->save(w);
    a.write(kCheckpointModelKey, w);
    a.save_to(mismatch);
  }
  const std::string e = error_of([&] { load_checkpoint(mismatch); });
  EXPECT_NE(e.find("config mismatch"), std::string::npos) << e;

  // Saving with a config that did not build the model.
  const std::string e2 = error_of([&] { save_checkpoint(mismatch + "2", model, wider); });
  EXPECT_NE(e2.find("model.local_net.hidden"), std::string::npos) << e2;
  for (const auto& p : {junk, other, mismatch}) std::filesystem::remove(p);
}

TEST(Checkpoint, WithConfigKeepsTheWeightsAndTakesRunTimeSettings) {
  torch::manual_seed(4);
  Checkpoint ck;
  ck.config = test::tiny_config();
  ck.model = GearsModel(ck.config);
  ck.model->eval();
  ModelConfig iterative = ck.config;
  iterative.inference.refine_iterations = 3;
  const Checkpoint it = with_config(ck, iterative);
  EXPECT_EQ(it.model->config().inference.refine_iterations, 3);
  EXPECT_FALSE(it.model->is_training());
  const auto a = ck.model->named_parameters(), b = it.model->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
  // Its own storage: training one does not move the other.
  {
    torch::NoGradGuard g;
    for (auto& p : it.model->parameters()) p.add_(1.0);
  }
  for (const auto& p : a) EXPECT_FALSE(torch::equal(p.value(), b[p.key()])) << p.key();
  ModelConfig other = ck.config;
  other.local_net.out += 4;
  EXPECT_NE(error_of([&] { with_config(ck, other); }).find("model.local_net.out"),
            std::string::npos);
}
