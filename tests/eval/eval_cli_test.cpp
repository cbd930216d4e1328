/// @file
/// @brief End to end on a tiny dataset and a tiny untrained model made here: retrieval finds a
/// training frame's own hand, and `gears eval --baselines --ablations` writes the three report
/// files with every method row; errors name the dataset and split.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <stdexcept>

#include "data/sequence_test_util.hpp"
#include "gears/data/make_data.hpp"
#include "gears/data/mirror.hpp"
#include "gears/eval/baselines.hpp"
#include "gears/eval/report.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/nn/checkpoint.hpp"
#include "io/io_test_util.hpp"
#include "nn/reference.hpp"

namespace fs = std::filesystem;
using namespace gears;

namespace {

fs::path work_dir() {
  const fs::path d = fs::path(GEARS_BINARY_DIR) / "tmp_eval_tests";
  fs::create_directories(d);
  return d;
}

/// A dataset of four procedural objects (two train, one val, one test), two cheap grasps
/// each (the hand over the object's top, as in the dataset tests), 12-frame clips, both
/// hands; each grasp has its lowest vertex 1 mm into the object. Each test makes its own
/// folder `name` (CTest may run them in parallel processes).
std::string tiny_dataset(const std::string& name, uint64_t seed = 5) {
  const fs::path out = work_dir() / name;
  fs::remove_all(out);
  const std::string hand = (work_dir() / (name + "_hand.npz")).string();
  test::closed_right_hand().save(hand);
  MakeDataOptions o;
  o.output = out.string();
  o.num_objects = 4;
  o.grasps_per_object = 2;
  o.seed = seed;
  o.hand = hand;
  o.object_resolution = 20;
  o.objects_per_shard = 2;
  o.progress = false;
  o.sequence.approach_frames = 8;
  o.sequence.carry_frames = 4;
  o.grasp_source = test::grasps_touching_the_top;
  make_data(o);
  return out.string();
}

/// The nn tests' tiny model, untrained, saved as a checkpoint (10-frame windows).
std::string tiny_checkpoint(const std::string& name, bool displacement) {
  ModelConfig c = test::tiny_config();
  c.cube.surface_samples = 2000;
  c.local.surface_samples = 500;
  c.displacement.blocks = 1;
  c.displacement.enabled = displacement;
  c.train.window = 10;
  torch::manual_seed(7);
  GearsModel model(c);
  model->eval();
  const std::string path = (work_dir() / name).string();
  save_checkpoint(path, model, c);
  return path;
}

/// What an eval CLI test evaluates, in a folder of its own (`tag`; CTest runs the tests at
/// once): the tiny dataset, the tiny model, and a run folder `no_disp_run` holding the
/// no-displacement ablation's best.ckpt.
struct CliInputs {
  std::string data, model;
  fs::path ablation_run;
};

CliInputs cli_inputs(const std::string& tag) {
  fs::create_directories(work_dir() / tag);
  CliInputs in;
  in.data = tiny_dataset(tag + "/data");
  in.model = tiny_checkpoint(tag + "/tiny.ckpt", true);
  in.ablation_run = work_dir() / tag / "no_disp_run";
  fs::create_directories(in.ablation_run);
  tiny_checkpoint(tag + "/no_disp_run/best.ckpt", false);
  return in;
}

/// Runs `gears ARGS`; `output` gets what it printed (stdout, then stderr).
int run_cli(const std::string& args, std::string* output = nullptr) {
  const test::ScratchDir logs;
  const test::CliRun run = test::run_gears_cli(logs, args);
  if (output) *output = run.out + run.err;
  return run.code;
}

}  // namespace

TEST(EvalRetrieval, FindsATrainingFramesOwnHand) {
  const Dataset ds = Dataset::open(tiny_dataset("data_retrieval"));
  const HandModel hand = dataset_right_hand(ds);
  RetrievalOptions o;
  o.frame_step = 1;
  o.progress = false;
  const NearestNeighbourRetrieval nn(ds, "train", hand, o);
  const std::vector<int> train = ds.sequences("train");
  ASSERT_FALSE(train.empty());
  int frames = 0;
  for (int id : train) frames += ds.entry(id).frames;
  EXPECT_EQ(nn.size(), frames);
  EXPECT_EQ(nn.sequences(), static_cast<int>(train.size()));
  EXPECT_NE(retrieval_method(nn).methods[0].description.find(
                std::to_string(frames) + " frames of " + std::to_string(train.size())),
            std::string::npos);
  // A training clip as the query: every frame's descriptor is in the database, so the
  // retrieved hand is the clip's own (or its mirror twin's, which is the same right hand).
  const Sequence clip = right_handed(ds.read(train[1]), hand);
  TriangleMesh mesh = TriangleMesh::load(ds.mesh_path(train[1]));
  if (ds.entry(train[1]).side == "left") mesh = mirror_mesh(mesh);
  const EvalObject object(std::move(mesh), EvalOptions{});
  const HandMotion got = nn.predict(task_of(clip), object);
  const HandMotion truth = clip_motion(clip, hand);
  EXPECT_LT(mpjpe(got.joints, truth.joints), 1e-4);
  EXPECT_LT((got.verts - truth.verts).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(EvalCli, BaselinesAndAblationsWriteEveryRow) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const auto [data, model, run] = cli_inputs("baselines");
  const fs::path out = work_dir() / "report";
  fs::remove_all(out);
  std::string printed;
  const int rc = run_cli("eval --model " + model + " --data " + data +
                             " --split test --baselines --ablations " + run.string() +
                             " --frame-step 2 --max-sequences 2 --no-progress -o " + out.string(),
                         &printed);
  ASSERT_EQ(rc, 0) << printed;
  EXPECT_NE(printed.find("paper Table 1"), std::string::npos) << printed;
  for (const char* f : {"report.md", "report.csv", "report.json"})
    ASSERT_TRUE(fs::exists(out / f)) << f;

  const EvalReport r = parse_report_json(test::read_text(out / "report.json"), "report.json");
  const std::vector<std::string> expected = {"ground truth",       "gears",
                                             "JointInitNet alone", "relaxed hand",
                                             "nearest neighbour",  "ablation no_disp_run"};
  ASSERT_EQ(r.overall.size(), expected.size());
  const int test_clips = 2;  // --max-sequences
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(r.overall[i].method, expected[i]);
    EXPECT_EQ(r.overall[i].sequences, test_clips) << expected[i];
    EXPECT_TRUE(std::isfinite(r.overall[i].mpjpe)) << expected[i];
    EXPECT_TRUE(std::isfinite(r.overall[i].penetration_depth)) << expected[i];
    // The dataset's clips carry their grasp frame: the held frames are measured too.
    EXPECT_GT(r.overall[i].held_frames, 0) << expected[i];
    EXPECT_LT(r.overall[i].held_frames, r.overall[i].frames) << expected[i];
    EXPECT_TRUE(std::isfinite(r.overall[i].mpjpe_held)) << expected[i];
    // and by phase: every frame in one bin, the bins from 0 on holding the held frames.
    const std::vector<int>& bins = r.overall[i].phase_frames;
    ASSERT_EQ(bins.size(), size_t(kPhaseBins)) << expected[i];
    EXPECT_EQ(std::accumulate(bins.begin(), bins.end(), 0), r.overall[i].frames) << expected[i];
    EXPECT_EQ(std::accumulate(bins.begin() + kPhaseBinsBefore, bins.end(), 0),
              r.overall[i].held_frames)
        << expected[i];
  }
  EXPECT_EQ(r.options.frame_step, 2);
  EXPECT_DOUBLE_EQ(r.overall[0].mpjpe, 0.0);  // the truth against itself
  EXPECT_GT(r.overall[1].mpjpe, 0.0);
  EXPECT_GT(r.overall[0].contact_frames, 0);  // the clips' carry frames hold the object
  EXPECT_DOUBLE_EQ(r.overall[0].contact_iou, 100.0);
  // The ablation has the same JointInitNet weights (same seed, built first) and no
  // displacement stage, so synthesis fits the very joints that "JointInitNet alone" fits: the
  // baseline reproduces the pipeline's own treatment of initial joints.
  EXPECT_NEAR(r.overall[5].mpjpe, r.overall[2].mpjpe, 1e-3);
  EXPECT_NEAR(r.overall[5].penetration_depth, r.overall[2].penetration_depth, 1e-3);
  const std::string md = test::read_text(out / "report.md");
  EXPECT_NE(md.find("w/o displacement"), std::string::npos);
  EXPECT_NE(md.find("## Targets: gears against its baselines"), std::string::npos);

  // Errors name what is wrong.
  std::string err;
  EXPECT_EQ(run_cli("eval --model " + model + " --data " + data + " --split nope -o " +
                        (work_dir() / "bad").string(),
                    &err),
            2);
  EXPECT_NE(err.find("--split: nope not in {train,val,test,all}"), std::string::npos) << err;
  EXPECT_EQ(run_cli("eval --model " + model + " --data /nonexistent/dataset -o " +
                        (work_dir() / "bad").string(),
                    &err),
            2);
  EXPECT_NE(err.find("/nonexistent/dataset"), std::string::npos) << err;
  EXPECT_EQ(run_cli("eval --help", &err), 0);
  EXPECT_NE(err.find("--baselines"), std::string::npos);
}

TEST(EvalCli, PenetrationTermIsTheSameForSynthesisAndJointInitNetAlone) {
  // With --penetration-weight, synthesis's fit and the JointInitNet-alone fit both get the term
  // on the same posed object: the no-displacement ablation, which synthesis fits from the
  // initial joints, still equals the baseline row. A negative weight is an error naming it.
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const CliInputs inputs = cli_inputs("penetration");
  const std::string &data = inputs.data, &model = inputs.model;
  const fs::path& run = inputs.ablation_run;
  auto eval = [&](const std::string& weight, const fs::path& out, std::string* printed) {
    fs::remove_all(out);
    return run_cli("eval --model " + model + " --data " + data +
                       " --split test --baselines --ablations " + run.string() +
                       " --frame-step 2 --max-sequences 2 --no-progress --no-truth"
                       " --penetration-weight " +
                       weight + " -o " + out.string(),
                   printed);
  };
  std::string printed;
  const fs::path out = work_dir() / "report_penetration";
  ASSERT_EQ(eval("1", out, &printed), 0) << printed;
  const EvalReport r = parse_report_json(test::read_text(out / "report.json"), "report.json");
  ASSERT_EQ(r.overall.size(), 5u);  // gears, JointInitNet alone, relaxed, retrieval, ablation
  EXPECT_EQ(r.overall[1].method, "JointInitNet alone");
  EXPECT_NEAR(r.overall[4].mpjpe, r.overall[1].mpjpe, 1e-3);
  EXPECT_NEAR(r.overall[4].penetration_depth, r.overall[1].penetration_depth, 1e-3);
  std::string err;
  EXPECT_NE(eval("-1", work_dir() / "bad_penetration", &err),
            0);  // CLI11 rejects it before the run
  EXPECT_NE(err.find("--penetration-weight"), std::string::npos) << err;
}

TEST(EvalCli, SplitAllAndTheRetrievalDatabaseOfAnotherDataset) {
  // --split all evaluates every clip of the dataset; --retrieval-data takes the retrieval
  // database from another dataset's train split. Evaluated on its own train split, retrieval
  // from the same dataset finds each frame's own hand, from another one it cannot.
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const CliInputs inputs = cli_inputs("split_all");
  const std::string other = tiny_dataset("split_all/other", 11);
  auto eval = [&](const std::string& args, const std::string& name) {
    const fs::path out = work_dir() / "split_all" / name;
    fs::remove_all(out);
    std::string printed;
    EXPECT_EQ(
        run_cli("eval --model " + inputs.model + " --data " + inputs.data +
                    " --no-progress --no-truth --frame-step 4 " + args + " -o " + out.string(),
                &printed),
        0)
        << printed;
    return parse_report_json(test::read_text(out / "report.json"), "report.json");
  };
  const EvalReport all = eval("--split all", "all");
  ASSERT_FALSE(all.overall.empty());
  const Dataset data = Dataset::open(inputs.data);
  EXPECT_EQ(all.overall[0].sequences, data.size());
  EXPECT_GT(all.overall[0].sequences, static_cast<int>(data.sequences("test").size()));
  // With every clip evaluated, the dataset's own train split is no retrieval database.
  const EvalReport no_db = eval("--split all --max-sequences 2 --baselines --no-retrieval", "nodb");
  ASSERT_EQ(no_db.overall.size(), 3u);  // gears, JointInitNet alone, relaxed
  EXPECT_EQ(no_db.overall[2].method, "relaxed hand");

  const std::string base = "--split train --max-sequences 2 --baselines --retrieval-frame-step 1 ";
  const EvalReport own = eval(base, "own");
  const EvalReport away = eval(base + "--retrieval-data " + other, "away");
  ASSERT_EQ(own.overall.size(), 4u);  // gears, JointInitNet alone, relaxed, retrieval
  ASSERT_EQ(away.overall.size(), 4u);
  EXPECT_LT(own.overall[3].mpjpe, 1e-3);
  EXPECT_GT(away.overall[3].mpjpe, 0.5);
  EXPECT_NEAR(away.overall[0].mpjpe, own.overall[0].mpjpe, 1e-6);  // the model rows as before

  std::string err;
  EXPECT_EQ(run_cli("eval --model " + inputs.model + " --data " + inputs.data +
                        " --baselines --retrieval-data /nonexistent/db -o " +
                        (work_dir() / "split_all" / "bad").string(),
                    &err),
            2);
  EXPECT_NE(err.find("/nonexistent/db"), std::string::npos) << err;
  EXPECT_EQ(
      run_cli("eval --model " + inputs.model + " --data " + inputs.data +
                  " --split all --baselines -o " + (work_dir() / "split_all" / "bad").string(),
              &err),
      2);
  EXPECT_NE(err.find("--retrieval-data DIR"), std::string::npos) << err;
}

TEST(EvalCli, AdaptedModelsByObject) {
  // --adapted DIR takes each test object's own checkpoint, DIR/OBJECT.ckpt. With the model
  // itself as every object's checkpoint, "gears, adapted" is the "gears" row; an object without
  // one, or one adapted to another mesh, is an error naming the file.
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const CliInputs inputs = cli_inputs("adapted");
  const Dataset data = Dataset::open(inputs.data);
  const fs::path adapted = work_dir() / "adapted" / "per_object";
  fs::remove_all(adapted);
  fs::create_directories(adapted);
  auto eval = [&](const fs::path& out, std::string* printed) {
    fs::remove_all(out);
    return run_cli("eval --model " + inputs.model + " --data " + inputs.data +
                       " --split test --no-truth --no-progress --frame-step 4 --adapted " +
                       adapted.string() + " -o " + out.string(),
                   printed);
  };
  std::string printed;
  EXPECT_EQ(eval(work_dir() / "adapted" / "missing", &printed), 2);
  const std::string object = data.entry(data.sequences("test").front()).object;
  EXPECT_NE(printed.find(object + ".ckpt"), std::string::npos) << printed;
  EXPECT_NE(printed.find("gears adapt"), std::string::npos) << printed;

  // A checkpoint adapted to another mesh (its meta says so) is refused, naming that object.
  Checkpoint elsewhere = load_checkpoint(inputs.model);
  elsewhere.meta["adapted_to"] = {
      {"object", "elsewhere"},
      {"mesh_fingerprint",
       {{"vertices", 3}, {"faces", 1}, {"box_min_m", {0, 0, 0}}, {"box_max_m", {1, 1, 0}}}}};
  save_checkpoint((adapted / (object + ".ckpt")).string(), elsewhere.model, elsewhere.config,
                  elsewhere.meta);
  EXPECT_EQ(eval(work_dir() / "adapted" / "elsewhere", &printed), 2);
  EXPECT_NE(printed.find("adapted to object 'elsewhere'"), std::string::npos) << printed;

  for (int id : data.sequences("test"))
    fs::copy_file(inputs.model, adapted / (data.entry(id).object + ".ckpt"),
                  fs::copy_options::overwrite_existing);
  const fs::path out = work_dir() / "adapted" / "report";
  ASSERT_EQ(eval(out, &printed), 0) << printed;
  const EvalReport r = parse_report_json(test::read_text(out / "report.json"), "report.json");
  ASSERT_EQ(r.overall.size(), 2u);  // gears, gears adapted
  EXPECT_EQ(r.overall[1].method, "gears, adapted");
  EXPECT_NEAR(r.overall[1].mpjpe, r.overall[0].mpjpe, 1e-9);
  EXPECT_NEAR(r.overall[1].penetration_depth, r.overall[0].penetration_depth, 1e-9);
}

TEST(EvalCli, AdaptMakesAModelOfOneObject) {
  // `gears adapt` end to end on a sphere: real grasp synthesis (two grasps), one clip each, one
  // epoch of the tiny model; the result names the object and loads as a checkpoint.
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const fs::path dir = work_dir() / "adapt_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const TriangleMesh ball = icosphere(0.035f, 3);
  write_mesh((dir / "ball.obj").string(), ball.vertices, ball.faces);
  const std::string model = tiny_checkpoint("adapt_cli/tiny.ckpt", true);
  std::string printed;
  ASSERT_EQ(run_cli("-q adapt " + (dir / "ball.obj").string() + " -o " +
                        (dir / "ball.ckpt").string() + " --model " + model +
                        " --grasps 2 --sequences-per-grasp 1 --no-left --epochs 1 --threads 1",
                    &printed),
            0)
      << printed;
  EXPECT_NE(printed.find("adapted to 'ball': 2 grasps, 2 clips"), std::string::npos) << printed;
  const Checkpoint adapted = load_checkpoint((dir / "ball.ckpt").string());
  EXPECT_EQ(adapted.meta["adapted_to"]["object"], "ball");
  EXPECT_EQ(adapted.meta["init_from"], model);
  EXPECT_EQ(run_cli("adapt " + (dir / "ball.obj").string() + " -o " + (dir / "ball.npz").string(),
                    &printed),
            2);  // not a checkpoint's name, refused before any work
  EXPECT_NE(printed.find(".ckpt"), std::string::npos) << printed;
}

TEST(EvalJournal, AKilledRunContinuesWhereItStoppedWithTheSameReport) {
  const std::string data = tiny_dataset("journal");
  const Dataset dataset = Dataset::open(data);
  const HandModel hand = test::closed_right_hand();
  const MethodGroup relaxed = relaxed_hand_method(hand);
  int calls = 0, killed_at = -1;
  const MethodGroup counted{relaxed.methods, [&](const Sequence& task, const EvalObject& object) {
                              if (calls == killed_at) throw std::runtime_error("killed");
                              ++calls;
                              return relaxed.predict(task, object);
                            }};
  DatasetEvalOptions o;
  o.split = "train";
  o.max_sequences = 4;
  o.progress = false;
  o.metrics.frame_step = 4;
  const EvalReport whole = evaluate_dataset(dataset, hand, {counted}, o);  // no journal
  ASSERT_EQ(calls, 4);

  o.journal = (work_dir() / "journal.jsonl").string();
  fs::remove(o.journal);
  calls = 0;
  killed_at = 2;
  EXPECT_THROW(evaluate_dataset(dataset, hand, {counted}, o), std::runtime_error);
  { std::ofstream(o.journal, std::ios::app) << "{\"sequence\": \"torn"; }  // a kill mid-line
  calls = 0;
  killed_at = -1;
  const EvalReport resumed = evaluate_dataset(dataset, hand, {counted}, o);
  EXPECT_EQ(calls, 2);  // the two clips the killed run had not finished
  EXPECT_EQ(report_json(resumed), report_json(whole));

  // Another run (other options) does not take this one's clips.
  o.metrics.frame_step = 2;
  calls = 0;
  evaluate_dataset(dataset, hand, {counted}, o);
  EXPECT_EQ(calls, 4);
  o.journal_key = "another model";
  calls = 0;
  evaluate_dataset(dataset, hand, {counted}, o);
  EXPECT_EQ(calls, 4);
}
