/// @file
/// @brief `gears synthesize TASK -o OUT.npz`: hand poses that grasp the object along the given
/// hand and object trajectories (DESIGN §1).
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "export_glb.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/io/sequence_io.hpp"
#include "gears/synth/synthesize.hpp"
#include "gears/train/object_adaptation.hpp"

namespace gears::cli {

namespace {

struct SynthesizeArgs {
  std::string task, out, model, mesh, unit, hand, device, glb;
  bool no_fit = false, verts = false, unknown_shape = false, fit_wrist_orientation = false,
       hold_grasp = false, fit_world_frame = false, rig = false;
  int window = 0, overlap = -1;
  float penetration_weight = FitOptions().w_penetration;
  int penetration_vertices = FitOptions().penetration_vertices;
  uint64_t seed = 0;
};

void run(const SynthesizeArgs& a) {
  Sequence task = read_task(a.task);
  const TriangleMesh mesh = task_object(a.task, task, a.mesh, a.unit);
  Checkpoint ckpt =
      load_checkpoint(a.model.empty() ? shipped_model("synthesize") : a.model,
                      a.device.empty() ? std::nullopt : std::optional<std::string>(a.device));
  if (const std::string other = adapted_to_other_mesh(ckpt, mesh); !other.empty())
    log_warn("synthesize: " + other);
  if (const int trained = ckpt.model->config().train.window; a.window && a.window != trained)
    log_warn("synthesize: windows of " + std::to_string(a.window) +
             " frames; the model was trained on " + std::to_string(trained) +
             "-frame windows, and other lengths are not what it learnt");
  const HandModel hand = load_hand_or_default(a.hand, "right");
  SynthesisOptions o;
  o.fit = !a.no_fit;
  o.fitting.hold_wrist_orientation = !a.fit_wrist_orientation;
  o.write_vertices = a.verts;
  o.window = a.window;
  o.overlap = a.overlap;
  o.seed = a.seed;
  o.progress = true;
  o.ignore_task_shape = a.unknown_shape;
  o.hold_grasp = a.hold_grasp;
  o.fitting.temporal_in_wrist_frame = !a.fit_world_frame;
  o.fitting.w_penetration = a.penetration_weight;
  o.fitting.penetration_vertices = a.penetration_vertices;
  if (!a.unknown_shape && task.hand_betas.size() && task.hand_betas.size() != hand.num_betas())
    GEARS_FAIL(a.task, ": key 'hand_betas' has ", task.hand_betas.size(),
               " values but the hand model has ", hand.num_betas(),
               " shape components; pass the matching --hand, or --unknown-shape to ignore it");
  SynthesisTimings times;
  Sequence out = synthesize(task, mesh, ckpt, hand, o, &times);
  // Keep the mesh reference valid from the output's folder.
  if (!task.has_embedded_mesh())
    out.obj_mesh = relative_mesh_path(resolve_obj_mesh(a.task, task), a.out);
  write_sequence(a.out, out);
  std::printf(
      "wrote %s: %d frames (sensors %.2fs, networks %.2fs, IK + local sensing %.2fs, fitting "
      "%.2fs)\n",
      a.out.c_str(), out.num_frames(), times.sensors, times.networks, times.ik_and_local,
      times.fitting);
  if (!a.glb.empty()) {
    std::fflush(stdout);  // the line above before the export's log
    GlbExportOptions g;
    g.hand_path = a.hand;
    g.rig = a.rig;
    g.object_mesh = &mesh;
    export_sequence_glb(out, a.out, a.glb, g);  // warns itself when --no-fit left no hand mesh
  }
}

void add_synthesize_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("synthesize",
                                 "Synthesize the hand grasping an object along given trajectories");
  static SynthesizeArgs a;
  cmd->add_option("TASK", a.task,
                  "Sequence .npz or .json: trajectories, object mesh and optionally hand_betas "
                  "(the hand's known shape); or an animated .glb/.gltf scene, read as gears task "
                  "reads it with its defaults")
      ->required();
  cmd->add_option("-o,--output", a.out,
                  "Output sequence .npz (joints, joints_init, hand parameters)")
      ->required()
      ->check(output_file({".npz"}));
  CLI::Option* glb =
      cmd->add_option("--glb", a.glb,
                      "Also write an animated .glb of the result (as gears export OUT.npz -o GLB)")
          ->check(output_file({".glb"}));
  cmd->add_flag("--rig", a.rig,
                "The --glb's hand as a skinned rig, joint rotations per frame (as gears export "
                "--rig)")
      ->needs(glb);
  cmd->add_option("--model", a.model, "Checkpoint (default: the shipped model)");
  cmd->add_option("--mesh", a.mesh, "Object mesh (default: the task's obj_mesh or embedded mesh)");
  cmd->add_option("--unit", a.unit,
                  "Length unit of the object mesh file: m, cm or mm (default: the task's "
                  "obj_mesh_unit, else m); kept in OUT")
      ->check(CLI::IsMember({"m", "cm", "mm"}));
  cmd->add_option("--hand", a.hand, "Hand model file (default: the open hand)");
  cmd->add_option("--device", a.device, "cpu, cuda or cuda:N (default: the checkpoint's)");
  cmd->add_option("--window", a.window,
                  "Frames per window, 2 to " + std::to_string(kMaxSynthesisWindow) +
                      " (default: the model's training window)")
      ->check(CLI::Range(2, kMaxSynthesisWindow));
  cmd->add_option("--overlap", a.overlap,
                  "Frames shared by neighbouring windows, fewer than a window (default -1: half)")
      ->check(at_least(-1));
  cmd->add_option("--seed", a.seed, "Seed of the cube-sensor draws");
  cmd->add_flag("--no-fit", a.no_fit, "Skip hand fitting: joints only");
  add_penetration_options(cmd, a.penetration_weight, a.penetration_vertices, "the hand fit");
  cmd->add_flag("--fit-wrist-orientation", a.fit_wrist_orientation,
                "Let fitting change the hand's global orientation as in the paper (Eq. 13); by "
                "default it keeps the task's wrist_orient");
  cmd->add_flag("--fit-world-frame", a.fit_world_frame,
                "Fitting smooths the joints (acceleration term, warm start) in the world, as "
                "the paper's Eq. 14; by default it smooths the fingers in the wrist frame, "
                "since the wrist's own motion is an input");
  cmd->add_flag("--hold-grasp", a.hold_grasp,
                "While the object keeps its pose in the wrist frame (held or carried), hold the "
                "grasp: each frame's joints become the mean of the hold so far, so the fingers do "
                "not wander (not in the paper)");
  cmd->add_flag("--verts", a.verts, "Also store the hand vertices (T,V,3)");
  cmd->add_flag(
      "--unknown-shape", a.unknown_shape,
      "Ignore the task's hand_betas: predict the mean hand and fit the shape (paper §3.4)");
  cmd->callback([] { run(a); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "synthesize", add_synthesize_command);

}  // namespace gears::cli
