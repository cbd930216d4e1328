/// @file
/// @brief `gears make-data -o DIR --objects N|DIR ...`: a synthetic training dataset
/// (objects → static grasps → sequences of paper §3.5 → shards); see docs/DATA.md.
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/data/dataset.hpp"
#include "gears/data/make_data.hpp"

namespace gears::cli {

namespace {

struct MakeDataArgs {
  MakeDataOptions opt;
  std::string objects;
  std::string shard;
  std::string unit = "m";
  std::vector<std::string> merge;
  std::vector<double> transfer_scale;
  double max_iv_cm3 = 2.0;
  bool no_left = false;
  bool no_table = false;
};

/// "i/N" → (i, N).
void parse_shard(const std::string& s, int& i, int& n) {
  const size_t slash = s.find('/');
  GEARS_CHECK(slash != std::string::npos, "make-data: --shard takes i/N (e.g. 3/16), got '", s,
              "'");
  try {
    i = std::stoi(s.substr(0, slash));
    n = std::stoi(s.substr(slash + 1));
  } catch (const std::exception&) {
    GEARS_FAIL("make-data: --shard takes i/N with integers, got '", s, "'");
  }
}

void run(MakeDataArgs& a) {
  if (!a.merge.empty()) {
    GEARS_CHECK(!a.opt.output.empty(), "make-data --merge: give the output folder with -o DIR");
    merge_datasets(a.opt.output, a.merge);
    std::cout << describe_dataset(a.opt.output);
    return;
  }
  MakeDataOptions& o = a.opt;
  if (!a.objects.empty()) {
    char* end = nullptr;
    const long n = std::strtol(a.objects.c_str(), &end, 10);
    if (end != nullptr && *end == '\0' && n > 0) {
      o.num_objects = static_cast<int>(n);
    } else {
      GEARS_CHECK(std::filesystem::is_directory(a.objects), "make-data: --objects '", a.objects,
                  "' is neither a positive number nor a folder of meshes");
      o.objects_dir = a.objects;
    }
  }
  if (!a.shard.empty()) parse_shard(a.shard, o.shard_index, o.shard_count);
  if (!a.transfer_scale.empty()) {
    GEARS_CHECK(a.transfer_scale.size() == 2,
                "make-data: --transfer-scale takes MIN,MAX (e.g. 0.8,1.25), got ",
                a.transfer_scale.size(), " values");
    o.transfer_min_scale = a.transfer_scale[0];
    o.transfer_max_scale = a.transfer_scale[1];
  }
  o.unit = parse_length_unit(a.unit);
  o.left_hands = !a.no_left;
  o.sequence.table_check = !a.no_table;
  o.sequence.max_intersection_volume = a.max_iv_cm3 * 1e-6;
  o.progress = !quiet();
  if (!o.static_grasps.empty() && o.grasps_per_object == 8) o.grasps_per_object = 0;  // all
  const MakeDataSummary s = make_data(o);
  std::cout << s.text();
  if (o.shard_count == 1) std::cout << describe_dataset(o.output);
}

void add_make_data_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "make-data", "Make a training dataset: objects, static grasps, sequences (paper §3.5)");
  static MakeDataArgs a;
  MakeDataOptions& o = a.opt;
  cmd->add_option("-o,--output", o.output, "dataset folder to create (or resume)")
      ->required()
      ->check(output_folder());
  cmd->add_option("--objects", a.objects,
                  "N procedural objects (kinds cycling, 2-30 cm), or a folder of meshes");
  cmd->add_option("--kinds", o.kinds,
                  "procedural kinds to cycle through, e.g. mug,bottle (default: all of box, "
                  "sphere, cylinder, capsule, ellipsoid, torus, cone, superquadric, mug, "
                  "bottle, hammer, pan)")
      ->delimiter(',');
  cmd->add_option("--betas-std", o.grasp.betas_std,
                  "σ of each hand-shape coefficient, drawn per grasp (0: the mean hand)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--sdf-pitch", o.grasp.sdf_pitch,
                  "signed-distance grid spacing of grasp synthesis, m (0: 2.5 mm, finer than a "
                  "mug's wall)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--unit", a.unit,
                  "unit of the mesh files in --objects DIR, and of a --static-grasps file's "
                  "mesh when the file does not record one: m, cm or mm")
      ->capture_default_str()
      ->check(CLI::IsMember({"m", "cm", "mm"}));
  cmd->add_option("--static-grasps", o.static_grasps,
                  "static grasp file(s) (npz as `gears grasp` writes), one object each");
  cmd->add_option("--grasps-per-object", o.grasps_per_object,
                  "grasps synthesised per object (static files: 0 = all)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--size-transfers", o.size_transfers,
                  "resized copies of each training object, its grasps carried over (paper §4.1)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--transfer-scale", a.transfer_scale,
                  "MIN,MAX of the copies' scales, drawn log-uniformly (default 0.8,1.25)")
      ->delimiter(',');
  cmd->add_option("--splits", o.only_splits,
                  "make only the objects of these splits, e.g. test (their clips are those of "
                  "the full run)")
      ->delimiter(',');
  cmd->add_option("--sequences-per-grasp", o.sequences_per_grasp, "reaches per grasp")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--seed", o.seed, "random seed; same seed, same bytes")->capture_default_str();
  cmd->add_option("--shard", a.shard, "make only shards k with k mod N = i (array job i/N)");
  cmd->add_flag("--resume", o.resume, "finish a killed run: keep complete shards, redo the rest");
  cmd->add_option("--merge", a.merge, "join the folders of --shard jobs into -o DIR")
      ->expected(1, -1);
  cmd->add_option("--hand", o.hand, "right hand file (default: the open hand)");
  cmd->add_option("--frames", o.sequence.approach_frames,
                  "frames of the reach, the grasp being the last")
      ->capture_default_str()
      ->check(at_least(2));
  cmd->add_option("--carry-frames", o.sequence.carry_frames,
                  "frames of hold-and-carry after the grasp (0: none)")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--reach-speed", o.sequence.reach_speed,
                  "mean reach speed, m/s (start distance = (frames-1) * speed / fps)")
      ->capture_default_str()
      ->check(positive());
  cmd->add_option("--pose-noise", o.sequence.pose_noise, "σ of the start-pose noise, rad")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--orient-noise", o.sequence.orient_noise,
                  "σ of the start-orientation noise, rad")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--max-iv", a.max_iv_cm3,
                  "drop sequences whose largest intersection volume exceeds this, cm³")
      ->capture_default_str()
      ->check(non_negative());
  cmd->add_option("--objects-per-shard", o.objects_per_shard, "objects per shard")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--resolution", o.object_resolution,
                  "marching-cubes samples along a procedural object's largest extent")
      ->capture_default_str()
      ->check(at_least(8));
  cmd->add_flag("--no-left", a.no_left, "do not add the mirrored left-hand clips");
  cmd->add_flag("--no-table-check", a.no_table,
                "keep clips whose hand goes below the table (z < 0) the object starts on");
  cmd->callback([] { run(a); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "make-data", add_make_data_command);

}  // namespace gears::cli
