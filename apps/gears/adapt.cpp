/// @file
/// @brief `gears adapt MESH -o OUT.ckpt`: a model adapted to one object (train/object_adaptation).
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "gears/core/log.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/train/object_adaptation.hpp"

namespace gears::cli {

namespace {

struct AdaptArgs {
  ObjectAdaptationOptions opt;
  std::string unit = "m";
  bool left = false;
};

void run(AdaptArgs& a) {
  ObjectAdaptationOptions& o = a.opt;
  if (o.model.empty()) o.model = shipped_model("adapt");
  o.data.unit = parse_length_unit(a.unit);
  o.data.left_hands = a.left;
  o.progress = !quiet();
  const ObjectAdaptationResult r = adapt_to_object(o);
  char line[256];
  std::snprintf(line, sizeof line,
                "adapted to '%s': %d grasps, %d clips, %.0f s; training clips: JointInitNet "
                "%.2f mm, refined %.2f mm (first epoch) -> %.2f mm (last)\n",
                r.object.c_str(), r.grasps, r.clips, r.seconds, 1e3 * r.init_mpjpe,
                1e3 * r.first_epoch_mpjpe, 1e3 * r.last_epoch_mpjpe);
  std::cout << line << "wrote " << o.output << "; use it with: gears synthesize TASK --model "
            << o.output << " --mesh " << o.mesh << "\n";
}

void add_adapt_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "adapt",
      "Adapt a model to one object: synthesise grasps of its mesh, make clips of them and "
      "fine-tune the displacement stage on them (the JointInitNet frozen)");
  static AdaptArgs a;
  ObjectAdaptationOptions& o = a.opt;
  cmd->add_option("MESH", o.mesh, "the object's mesh (obj, ply, stl, off, glb; closed)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", o.output, "the adapted checkpoint (.ckpt)")
      ->required()
      ->check(output_file({".ckpt"}));
  cmd->add_option("--model", o.model, "the checkpoint to adapt (default: the shipped model)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--unit", a.unit, "unit of the mesh file: m, cm or mm")->capture_default_str();
  cmd->add_option("--grasps", o.grasps, "static grasps to synthesise")->capture_default_str();
  cmd->add_option("--sequences-per-grasp", o.data.sequences_per_grasp, "reaches per grasp")
      ->capture_default_str();
  cmd->add_flag("--left,!--no-left", a.left,
                "also each clip mirrored as a left hand (off by default: training mirrors a "
                "left clip back to its right clip, so it adds time and no grasp)");
  cmd->add_option("--epochs", o.epochs, "fine-tuning epochs (one cosine cycle)")
      ->capture_default_str();
  cmd->add_option("--lr", o.lr, "learning rate at the start")->capture_default_str();
  cmd->add_option("--lr-min", o.lr_min, "learning rate at the end")->capture_default_str();
  cmd->add_option("--seed", o.data.seed, "seed of the grasps and clips")->capture_default_str();
  cmd->add_option("--hand", o.data.hand, "right hand file (default: the open hand)");
  cmd->add_option("--work", o.work_dir,
                  "work folder: the clips and the training run, kept so that a killed run "
                  "resumes (default: OUT.ckpt.work; remove it to start over with other "
                  "settings)");
  cmd->add_option("--threads", o.threads, "torch threads (default: all cores)")->check(at_least(1));
  cmd->callback([] { run(a); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "adapt", add_adapt_command);

}  // namespace gears::cli
