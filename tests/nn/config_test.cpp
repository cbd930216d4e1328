/// @file
/// @brief ModelConfig: the shipped configs, JSON round trip, errors naming the key path.
#include "gears/nn/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include <nlohmann/json.hpp>

#include "gears/core/error.hpp"

using namespace gears;
using nlohmann::json;

namespace {
std::string error_of(const json& j) {
  try {
    model_config_from_json(j, "test.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ModelConfig, PaperConfigHasDesignSizes) {
  const ModelConfig c = load_model_config(GEARS_SOURCE_DIR "/configs/paper.json");
  EXPECT_DOUBLE_EQ(c.cube.side, 0.24);
  EXPECT_DOUBLE_EQ(c.cube.offset[0], -0.12);
  EXPECT_DOUBLE_EQ(c.cube.offset[1], -0.12);
  EXPECT_EQ(c.cube.num_points, 2000);
  EXPECT_EQ(c.trajectory.feature_dim(), 252);
  EXPECT_DOUBLE_EQ(c.local.radius, 0.025);
  EXPECT_EQ(c.local.max_points, 300);
  EXPECT_EQ(c.joint_init.encoder_hidden, (std::vector<int>{64, 128}));
  EXPECT_EQ(c.joint_init.object_feature + c.trajectory.feature_dim(), 316);
  EXPECT_EQ(c.joint_init.head_hidden, (std::vector<int>{128, 256, 128}));
  EXPECT_EQ(c.local_net.hidden, (std::vector<int>{64, 128, 128}));
  EXPECT_EQ(c.d_model(), 256);
  EXPECT_EQ(c.displacement.heads, 4);
  EXPECT_EQ(c.displacement.ffn, 512);
  EXPECT_EQ(c.displacement.blocks, 2);
  EXPECT_EQ(c.train.window, 30);
  EXPECT_EQ(c.train.stride, 15);
  EXPECT_EQ(c.train.batch, 16);
  EXPECT_DOUBLE_EQ(c.train.lr, 5e-4);
  EXPECT_DOUBLE_EQ(c.train.lr_min, 5e-5);
  EXPECT_EQ(c.train.t0_epochs, 50);
  EXPECT_EQ(c.train.epochs, 500);
  // The defaults are the paper config too.
  EXPECT_EQ(model_config_to_json(c), model_config_to_json(ModelConfig()));
}

TEST(ModelConfig, CpuSmallParsesAndIsSmaller) {
  const ModelConfig c = load_model_config(GEARS_SOURCE_DIR "/configs/cpu-small.json");
  EXPECT_EQ(c.cube.num_points, 256);
  EXPECT_EQ(c.local.max_points, 32);
  EXPECT_EQ(c.d_model(), 64);
  EXPECT_EQ(c.displacement.heads, 2);
  EXPECT_EQ(c.displacement.ffn, 128);
  const ModelConfig paper = load_model_config(GEARS_SOURCE_DIR "/configs/paper.json");
  EXPECT_LT(c.cube.num_points, paper.cube.num_points);
  EXPECT_LT(c.d_model(), paper.d_model());
}

TEST(ModelConfig, AblationsDifferFromCpuSmallInTheirOneSwitch) {
  // Table 3 compares the shipped model with models that change one switch each: with that
  // switch (and the name) put back, every ablation config is cpu-small (loss included).
  const ModelConfig small = load_model_config(GEARS_SOURCE_DIR "/configs/cpu-small.json");
  const std::string dir = GEARS_SOURCE_DIR "/configs/ablations/";
  ModelConfig no_local = load_model_config(dir + "no-local.json");
  EXPECT_EQ(no_local.local.radius, 0.0);
  no_local.local.radius = small.local.radius;
  // Table 3's radius rows: r = 20 and 30 mm beside the shipped 25 mm.
  ModelConfig r20 = load_model_config(dir + "r-20mm.json");
  EXPECT_DOUBLE_EQ(r20.local.radius, 0.02);
  r20.local.radius = small.local.radius;
  ModelConfig r30 = load_model_config(dir + "r-30mm.json");
  EXPECT_DOUBLE_EQ(r30.local.radius, 0.03);
  r30.local.radius = small.local.radius;
  ModelConfig fc = load_model_config(dir + "fc-mixer.json");
  EXPECT_EQ(fc.displacement.mixer, "fc");
  fc.displacement.mixer = small.displacement.mixer;
  ModelConfig iterative = load_model_config(dir + "iterative.json");
  EXPECT_GT(iterative.inference.refine_iterations, 1);
  iterative.inference.refine_iterations = small.inference.refine_iterations;
  for (ModelConfig* c : {&no_local, &r20, &r30, &fc, &iterative}) {
    c->name = small.name;
    EXPECT_EQ(model_config_to_json(*c), model_config_to_json(small));
  }
}

TEST(ModelConfig, EveryKeySurvivesTheJsonRoundTrip) {
  // Change every setting away from its default; writing and reading must keep each one.
  ModelConfig c;
  c.name = "x";
  c.cube.side = 0.3;
  c.cube.offset = {0.01, 0.02, 0.03};
  c.cube.num_points = 7;
  c.cube.surface_samples = 1234;
  c.trajectory.samples = 5;
  c.trajectory.step = 2;
  c.trajectory.fps = 60;
  c.local.radius = 0.01;
  c.local.max_points = 9;
  c.local.surface_samples = 321;
  c.rays.directions = 14;
  c.rays.max_distance = 0.07;
  c.joint_init.encoder_hidden = {8};
  c.joint_init.object_feature = 12;
  c.joint_init.head_hidden = {16, 8};
  c.joint_init.dropout = 0.2;
  c.local_net.hidden = {4, 8};
  c.local_net.out = 12;
  c.local_net.pool = "max";
  c.local_net.embed_hidden = {};
  c.local_net.embed_out = 12;
  c.displacement.enabled = false;
  c.displacement.mixer = "fc";
  c.displacement.blocks = 3;
  c.displacement.heads = 3;
  c.displacement.ffn = 10;
  c.displacement.dropout = 0.3;
  c.displacement.frame_context = true;
  c.train.window = 11;
  c.train.stride = 4;
  c.train.batch = 3;
  c.train.lr = 0.1;
  c.train.lr_min = 0.01;
  c.train.t0_epochs = 2;
  c.train.epochs = 5;
  c.train.weight_decay = 0.5;
  c.train.init_weight = 0.25;
  c.train.disp_weight = 0.75;
  c.train.init_noise = 0.004;
  c.train.init_bend = 0.15;
  c.train.disp_loss = "distance";
  c.train.refine_passes = 2;
  c.train.seed = 42;
  c.data.use_synthetic = false;
  c.inference.refine_iterations = 2;
  const nlohmann::json j = model_config_to_json(c);
  EXPECT_EQ(j, model_config_to_json(model_config_from_json(j, "round trip")));
  EXPECT_NE(j, model_config_to_json(ModelConfig()));
  EXPECT_EQ(model_config_from_json(j, "round trip").cube.surface_samples, 1234);
}

TEST(ModelConfig, JsonRoundTripAndPartialFiles) {
  ModelConfig c;
  c.local.radius = 0.0;
  c.displacement.mixer = "fc";
  c.inference.refine_iterations = 3;
  c.data.use_synthetic = false;
  c.train.seed = 1234567890123ULL;
  const json j = model_config_to_json(c);
  EXPECT_EQ(model_config_to_json(model_config_from_json(j)), j);
  // Absent keys keep their defaults.
  const ModelConfig p =
      model_config_from_json(json::parse(R"({"model":{"displacement":{"heads":8}}})"));
  EXPECT_EQ(p.displacement.heads, 8);
  EXPECT_EQ(p.displacement.ffn, 512);
  EXPECT_EQ(p.cube.num_points, 2000);
}

TEST(ModelConfig, BadTypeNamesKeyPathAndType) {
  const std::string e = error_of(json::parse(R"({"model":{"displacement":{"heads":"four"}}})"));
  EXPECT_NE(e.find("test.json"), std::string::npos) << e;
  EXPECT_NE(e.find("model.displacement.heads"), std::string::npos) << e;
  EXPECT_NE(e.find("integer"), std::string::npos) << e;
  const std::string e2 = error_of(json::parse(R"({"sensors":{"cube":{"offset":[1,2]}}})"));
  EXPECT_NE(e2.find("sensors.cube.offset"), std::string::npos) << e2;
  EXPECT_NE(e2.find("3 numbers"), std::string::npos) << e2;
  const std::string e3 = error_of(json::parse(R"({"data":{"use_synthetic":1}})"));
  EXPECT_NE(e3.find("data.use_synthetic"), std::string::npos) << e3;
  EXPECT_NE(e3.find("boolean"), std::string::npos) << e3;
  const std::string e4 = error_of(json::parse(R"({"model":[]})"));
  EXPECT_NE(e4.find("'model' must be a JSON object"), std::string::npos) << e4;
}

TEST(ModelConfig, UnknownKeyAndBadValuesAreErrors) {
  const std::string e = error_of(json::parse(R"({"train":{"learning_rate":0.1}})"));
  EXPECT_NE(e.find("unknown key 'train.learning_rate'"), std::string::npos) << e;
  const std::string e2 = error_of(json::parse(R"({"model":{"displacement":{"heads":3}}})"));
  EXPECT_NE(e2.find("divisible"), std::string::npos) << e2;
  const std::string e3 = error_of(json::parse(R"({"model":{"displacement":{"mixer":"rnn"}}})"));
  EXPECT_NE(e3.find("model.displacement.mixer"), std::string::npos) << e3;
  const std::string e5 = error_of(json::parse(R"({"model":{"local_net":{"pool":"sum"}}})"));
  EXPECT_NE(e5.find("model.local_net.pool"), std::string::npos) << e5;
  const std::string e6 = error_of(json::parse(R"({"train":{"disp_loss":"huber"}})"));
  EXPECT_NE(e6.find("train.disp_loss"), std::string::npos) << e6;
  const std::string e7 = error_of(json::parse(R"({"sensors":{"rays":{"directions":-2}}})"));
  EXPECT_NE(e7.find("sensors.rays.directions"), std::string::npos) << e7;
  const std::string e8 = error_of(json::parse(R"({"sensors":{"rays":{"max_distance":0}}})"));
  EXPECT_NE(e8.find("sensors.rays.max_distance"), std::string::npos) << e8;
  const std::string e9 = error_of(json::parse(R"({"train":{"refine_passes":2}})"));
  EXPECT_NE(e9.find("train.refine_passes"), std::string::npos) << e9;
  EXPECT_NE(e9.find("inference.refine_iterations"), std::string::npos) << e9;
  EXPECT_EQ(
      error_of(json::parse(R"({"train":{"refine_passes":2},"inference":{"refine_iterations":2}})")),
      "");
  const std::string e4 = error_of(json::parse(R"({"device":"tpu"})"));
  EXPECT_NE(e4.find("device"), std::string::npos) << e4;
  EXPECT_THROW(load_model_config("/nonexistent/config.json"), Error);
}

TEST(ModelConfig, EveryConfigFileOfTheRepositoryLoadsUnderItsOwnName) {
  // configs/, its ablations and variants: each is a valid configuration (a variant is only run
  // for hours after it is committed), and no two share a name, which labels runs and logs.
  std::set<std::string> names;
  int files = 0;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(GEARS_SOURCE_DIR "/configs")) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    ModelConfig c;
    EXPECT_NO_THROW(c = load_model_config(entry.path().string())) << entry.path();
    EXPECT_TRUE(names.insert(c.name).second) << entry.path() << " repeats the name " << c.name;
  }
  EXPECT_GE(files, 6);  // paper, cpu-small, the ablations, the variants
}
