/// @file
/// @brief `gears eval --model CKPT --data DIR -o REPORT_DIR`: the paper's metrics (§4.2) of a
/// checkpoint on a dataset split, beside the baselines and ablations (issue 6).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/eval/baselines.hpp"
#include "gears/eval/evaluate.hpp"
#include "gears/eval/report.hpp"
#include "gears/synth/synthesize.hpp"
#include "gears/train/object_adaptation.hpp"

namespace fs = std::filesystem;

namespace gears::cli {

namespace {

struct EvalArgs {
  std::string model, data, split = "test", out, hand, device, retrieval_data, adapted;
  std::string command_line;  ///< every option's value (the journal's key)
  bool baselines = false, no_retrieval = false, no_truth = false, no_progress = false,
       unknown_shape = false, fit_wrist_orientation = false, hold_grasp = false,
       fit_world_frame = false;
  std::vector<std::string> ablations;
  int max_sequences = -1, frame_step = 1, retrieval_step = 2, retrieval_max = -1, iterative = 0;
  double voxel_pitch = 0.005;
  float penetration_weight = FitOptions().w_penetration;
  int penetration_vertices = FitOptions().penetration_vertices;
  uint64_t seed = 0;
};

/// A checkpoint file, or a training run folder (its best.ckpt, else last.ckpt).
std::string checkpoint_path(const std::string& p) {
  if (!fs::is_directory(p)) {
    GEARS_CHECK(fs::exists(p), "eval: checkpoint ", p, " does not exist");
    return p;
  }
  for (const char* name : {"best.ckpt", "last.ckpt"})
    if (fs::exists(fs::path(p) / name)) return (fs::path(p) / name).string();
  GEARS_FAIL("eval: run folder ", p, " has neither best.ckpt nor last.ckpt");
}

/// A short name for an ablation: the run folder's name, or the file's stem.
std::string ablation_name(const std::string& given, const std::string& file) {
  const fs::path f(file);
  const std::string stem = f.stem().string();
  if (fs::is_directory(given) || stem == "best" || stem == "last")
    return fs::absolute(f).parent_path().filename().string();
  return stem;
}

void run(const EvalArgs& a) {
  const Dataset dataset = Dataset::open(a.data);
  GEARS_CHECK(!dataset.sequences(a.split).empty(), "eval: dataset ", a.data,
              " has no sequences in split '", a.split, "' (splits: train, val, test, all)");
  GEARS_CHECK(!(a.split == "all" && a.baselines && !a.no_retrieval && a.retrieval_data.empty()),
              "eval: with --split all the retrieval baseline would look up the very clips it is "
              "evaluated on (the train split of ",
              a.data,
              "); give --retrieval-data DIR (e.g. the model's training data) or --no-retrieval");
  const HandModel hand = dataset_right_hand(dataset, a.hand);
  const std::optional<std::string> device =
      a.device.empty() ? std::nullopt : std::optional<std::string>(a.device);

  // Checkpoints outlive the groups that call them.
  std::vector<std::unique_ptr<Checkpoint>> models;
  SynthesisOptions so;
  so.write_vertices = true;
  so.log_reach = false;
  so.seed = a.seed;
  so.fitting.hold_wrist_orientation = !a.fit_wrist_orientation;
  so.fitting.w_penetration = a.penetration_weight;
  so.fitting.penetration_vertices = a.penetration_vertices;
  so.hold_grasp = a.hold_grasp;
  so.fitting.temporal_in_wrist_frame = !a.fit_world_frame;
  // Synthesis with the checkpoint `pick` gives for the clip's object.
  auto synth_by = [&hand, so](std::function<Checkpoint&(const EvalObject&)> pick) {
    return [pick, &hand, so](const Sequence& task, const EvalObject& object) {
      SynthesisOptions o = so;  // one penetration field per object, shared by all its clips
      if (o.fitting.w_penetration > 0) o.penetration_field = object.penetration_field();
      return synthesize(task, object.mesh(), pick(object), hand, o);
    };
  };
  auto synth_with = [&](Checkpoint* ck) {
    return synth_by([ck](const EvalObject&) -> Checkpoint& { return *ck; });
  };
  ModelMethodOptions mo;
  mo.fitting = so.fitting;
  mo.joint_init = a.baselines;

  const std::string model_file = checkpoint_path(a.model.empty() ? shipped_model("eval") : a.model);
  models.push_back(std::make_unique<Checkpoint>(load_checkpoint(model_file, device)));
  std::vector<MethodGroup> groups;
  groups.push_back(model_methods(synth_with(models.back().get()), hand, "gears",
                                 "full model (" + fs::path(model_file).filename().string() +
                                     "): synthesis with hand fitting" +
                                     (a.hold_grasp ? ", the grasp held (--hold-grasp)" : ""),
                                 mo));
  std::unique_ptr<NearestNeighbourRetrieval> retrieval;
  std::optional<Dataset> retrieval_dataset;
  if (a.baselines) {
    groups.push_back(relaxed_hand_method(hand));
    if (!a.no_retrieval) {
      RetrievalOptions ro;
      ro.box = models.front()->config.cube;
      ro.frame_step = a.retrieval_step;
      ro.max_sequences = a.retrieval_max;
      ro.seed = a.seed;
      ro.progress = !a.no_progress;
      if (!a.retrieval_data.empty()) retrieval_dataset = Dataset::open(a.retrieval_data);
      retrieval = std::make_unique<NearestNeighbourRetrieval>(
          retrieval_dataset ? *retrieval_dataset : dataset, "train", hand, ro);
      groups.push_back(retrieval_method(*retrieval));
    }
  }
  for (const std::string& given : a.ablations) {
    const std::string file = checkpoint_path(given);
    models.push_back(std::make_unique<Checkpoint>(load_checkpoint(file, device)));
    ModelMethodOptions ao = mo;
    ao.joint_init = false;
    groups.push_back(model_methods(synth_with(models.back().get()), hand,
                                   "ablation " + ablation_name(given, file),
                                   model_switches(models.back()->config) + " (" + file + ")", ao));
  }

  // --adapted DIR: each object's own checkpoint (gears adapt), loaded when its first clip comes.
  std::map<std::string, std::unique_ptr<Checkpoint>> adapted;
  if (!a.adapted.empty()) {
    GEARS_CHECK(fs::is_directory(a.adapted), "eval --adapted: ", a.adapted, " is not a folder");
    auto pick = [&adapted, &a, &dataset, device](const EvalObject& object) -> Checkpoint& {
      auto it = adapted.find(object.name());
      if (it == adapted.end()) {
        const fs::path file = fs::path(a.adapted) / (object.name() + ".ckpt");
        GEARS_CHECK(fs::exists(file), "eval --adapted: no ", file.string(), " for object '",
                    object.name(), "': make it with `gears adapt ",
                    (fs::path(a.data) / dataset.object(object.name()).mesh).string(), " -o ",
                    file.string(), "`");
        auto ckpt = std::make_unique<Checkpoint>(load_checkpoint(file.string(), device));
        const std::string other = adapted_to_other_mesh(*ckpt, object.mesh());
        GEARS_CHECK(other.empty(), "eval --adapted: ", file.string(), " for object '",
                    object.name(), "': ", other);
        it = adapted.emplace(object.name(), std::move(ckpt)).first;
      }
      return *it->second;
    };
    ModelMethodOptions ao = mo;
    ao.joint_init = false;
    groups.push_back(model_methods(synth_by(pick), hand, "gears, adapted",
                                   "the full model adapted to each object (gears adapt: its "
                                   "displacement stage fine-tuned on grasps gears synthesised of "
                                   "the object's mesh; " +
                                       a.adapted + "/OBJECT.ckpt)",
                                   ao));
  }

  if (a.iterative > 1) {
    // Table 3's iterative row: the full model's weights, refined refine_iterations times.
    ModelConfig c = models.front()->config;
    c.inference.refine_iterations = a.iterative;
    models.push_back(std::make_unique<Checkpoint>(with_config(*models.front(), c)));
    ModelMethodOptions ao = mo;
    ao.joint_init = false;
    groups.push_back(model_methods(synth_with(models.back().get()), hand,
                                   "ablation iterative x" + std::to_string(a.iterative),
                                   model_switches(c) + " (" + model_file + ")", ao));
  }

  DatasetEvalOptions eo;
  eo.split = a.split;
  eo.max_sequences = a.max_sequences;
  eo.include_truth = !a.no_truth;
  eo.known_shape = !a.unknown_shape;
  eo.progress = !a.no_progress;
  eo.metrics.frame_step = a.frame_step;
  eo.metrics.voxel_pitch = a.voxel_pitch;
  eo.metrics.seed = a.seed;
  // A killed run continues from the journal: same options and the same checkpoint files.
  fs::create_directories(a.out);
  eo.journal = (fs::path(a.out) / "journal.jsonl").string();
  eo.journal_key = a.command_line;
  for (const std::unique_ptr<Checkpoint>& m : models) eo.journal_key += "\n" + m->meta.dump();
  if (!a.adapted.empty()) {  // the adapted checkpoints, by name, size and time
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(a.adapted))
      if (e.path().extension() == ".ckpt")
        files.push_back(e.path().filename().string() + " " + std::to_string(e.file_size()) + " " +
                        std::to_string(e.last_write_time().time_since_epoch().count()));
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) eo.journal_key += "\n" + f;
  }
  const EvalReport report = evaluate_dataset(dataset, hand, groups, eo);
  write_report(a.out, report);
  fs::remove(eo.journal);
  std::cout << overall_table_markdown(report) << "\n"
            << "The last row is the paper's Table 1 figure for GEARS on GRAB, not measured here.\n"
            << "wrote " << (fs::path(a.out) / "report.md").string()
            << ", report.csv, report.json\n";
}

void add_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "Evaluate a checkpoint on a dataset split (MPJPE, PD, IV, C-IoU, jitter)");
  static EvalArgs a;
  cmd->add_option("--model", a.model,
                  "Checkpoint or training run folder (default: the shipped model)");
  cmd->add_option("--data", a.data, "Dataset folder (gears make-data)")->required();
  cmd->add_option("--split", a.split,
                  "Split to evaluate: train, val, test, or all (every clip, e.g. of objects "
                  "that are all new to the model)")
      ->capture_default_str()
      ->check(CLI::IsMember({"train", "val", "test", "all"}));
  cmd->add_option("-o,--output", a.out, "Report folder (report.md, report.csv, report.json)")
      ->required()
      ->check(output_folder());
  cmd->add_flag("--baselines", a.baselines,
                "Also JointInitNet alone, the relaxed hand and nearest-neighbour retrieval");
  cmd->add_option("--ablations", a.ablations,
                  "Checkpoints or run folders trained with Table 3 switches, one row each");
  cmd->add_option("--adapted", a.adapted,
                  "Folder of adapted checkpoints, OBJECT.ckpt for each object of the split "
                  "(gears adapt): adds the row 'gears, adapted'");
  cmd->add_option("--iterative", a.iterative,
                  "Also the iterative-refinement ablation: the model's refinement run N times")
      ->check(CLI::Range(2, 10));
  cmd->add_option("--max-sequences", a.max_sequences, "Evaluate the first N clips of the split")
      ->check(at_least(1));
  cmd->add_option("--frame-step", a.frame_step,
                  "PD, IV and contact metrics on every k-th frame (MPJPE/jitter use all)")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--voxel-pitch", a.voxel_pitch, "Voxel side of the intersection volume (m)")
      ->capture_default_str()
      ->check(positive());
  cmd->add_option("--retrieval-frame-step", a.retrieval_step,
                  "Every k-th training frame enters the retrieval database")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_flag("--no-retrieval", a.no_retrieval,
                "With --baselines: leave out nearest-neighbour retrieval (it needs a training "
                "split to look frames up in)");
  cmd->add_option("--retrieval-data", a.retrieval_data,
                  "Dataset whose train split is the retrieval database (default: --data's; "
                  "e.g. the model's own training data when --data holds new objects)");
  cmd->add_option("--retrieval-max-sequences", a.retrieval_max,
                  "Only the first N training clips enter the retrieval database")
      ->check(at_least(1));
  cmd->add_option("--hand", a.hand,
                  "Hand model file when the dataset ships none (default: the open hand)");
  cmd->add_option("--device", a.device, "cpu, cuda or cuda:N (default: the checkpoint's)");
  cmd->add_option("--seed", a.seed, "Seed of the sensor draws and contact samples");
  cmd->add_flag("--no-truth", a.no_truth, "Skip the ground-truth row");
  cmd->add_flag("--fit-wrist-orientation", a.fit_wrist_orientation,
                "Fitting (full model and JointInitNet alone) changes the hand's global "
                "orientation as in the paper (Eq. 13) instead of keeping the task's wrist_orient");
  cmd->add_flag("--unknown-shape", a.unknown_shape,
                "Withhold the clips' hand_betas: every method predicts the mean hand and fitting "
                "finds the shape (default: the shape is known, as the paper's target MANO hand)");
  add_penetration_options(cmd, a.penetration_weight, a.penetration_vertices,
                          "the fits of the full model and JointInitNet alone");
  cmd->add_flag("--fit-world-frame", a.fit_world_frame,
                "The fits of the full model and JointInitNet alone smooth the joints in the "
                "world as the paper's Eq. 14 (synthesize --fit-world-frame); by default the "
                "fingers in the wrist frame");
  cmd->add_flag("--hold-grasp", a.hold_grasp,
                "The full model and JointInitNet alone hold the grasp while the object keeps its "
                "pose in the wrist frame (synthesize --hold-grasp; not in the paper)");
  cmd->add_flag("--no-progress", a.no_progress, "No progress bars");
  cmd->callback([cmd] {
    // The journal's key: every option's value, as a config file would hold them.
    a.command_line = cmd->config_to_str(true, false);
    run(a);
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "eval", add_eval_command);

}  // namespace gears::cli
