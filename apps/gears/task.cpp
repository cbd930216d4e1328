/// @file
/// @brief `gears task SCENE.glb -o TASK.npz`: a synthesis task from an animated glTF scene (the
/// wrist's and the object's motion, the object's mesh), for `gears synthesize`.
#include <string>

#include "commands.hpp"
#include "gears/core/format.hpp"
#include "gears/core/log.hpp"
#include "gears/hand/hand_rig.hpp"
#include "gears/io/sequence_io.hpp"

namespace gears::cli {

namespace {

void add_task_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "task",
      "Make a synthesis task from an animated glTF scene: the wrist's motion from one node, the "
      "object's motion and mesh from another (e.g. a gears export --rig edited in Blender); "
      "then gears synthesize TASK.npz, or give gears synthesize the scene itself");
  static std::string scene, output;
  static GltfTaskOptions o;
  cmd->add_option("SCENE", scene, ".glb or .gltf with an animation")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", output, "the task: a sequence npz with the mesh embedded")
      ->required()
      ->check(output_file({".npz"}));
  cmd->add_option("--wrist", o.wrist_node,
                  "the node whose world frame is the wrist's (default: the node named 'wrist' or "
                  "'… wrist', else the root joint of the only skin)");
  cmd->add_option("--object", o.object_node,
                  "the node holding the object's mesh (default: the one a gears export marks, "
                  "else the one mesh that is not skinned)");
  cmd->add_option("--side", o.side,
                  "the hand: right or left (default: the side a gears rig records, else right)")
      ->check(CLI::IsMember({"right", "left"}));
  cmd->add_option("--fps", o.fps,
                  "frames per second to sample the animation at (default: the scene's, else 30)")
      ->check(positive());
  cmd->callback([] {
    const Sequence task = task_from_gltf(scene, o);
    write_sequence(output, task);
    log_info("task: " + std::to_string(task.num_frames()) + " frames at " + fixed(task.fps, 2) +
             " fps, a " + task.side + " hand, an object of " +
             std::to_string(task.obj_verts.rows()) + " vertices");
    std::cout << "wrote " << output << "; synthesize it with: gears synthesize " << output
              << " -o OUT.npz --glb OUT.glb\n";
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "task", add_task_command);

}  // namespace gears::cli
