/// @file
/// @brief A synthesis task from an animated glTF scene (`gears task SCENE.glb`, or `gears
/// synthesize SCENE.glb`): the wrist's motion from one node, the object's motion and mesh from
/// another. An animator edits the wrist and the object in Blender, Maya or a game engine (for
/// instance a `gears export --rig` of an earlier synthesis) and gears fills in the fingers.
#pragma once

#include <string>

#include "gears/core/sequence.hpp"
#include "gears/core/types.hpp"

namespace gears {

struct GltfTaskOptions {
  /// The node whose motion is the wrist's (its world frame is the hand's: DESIGN §3). Empty:
  /// the one node named "wrist" or ending in " wrist" (a `gears export --rig` has one per
  /// hand), else the root joint of the scene's only skin.
  std::string wrist_node;
  /// The node whose mesh and motion are the object's. Empty: the one node a gears export marks
  /// as an object, else the one node with a mesh that is not skinned.
  std::string object_node;
  /// The hand: "right" or "left". Empty: the side a gears rig of the wrist records, else right.
  std::string side;
  double fps = 0.0;  ///< frames per second to sample at; 0: the scene's (gears'), else 30
};

/// What an animated .glb or .gltf holds for a task.
struct GltfTask {
  /// The scene's first animation sampled at `fps` from its first to its last key (STEP, LINEAR
  /// and CUBICSPLINE keys), glTF's y-up world turned into gears' z-up one ((x, y, z) ↦
  /// (x, −z, y)), the object's mesh embedded (obj_verts, obj_faces) in the object node's frame
  /// with the node's constant scale baked in, the wrist's orientation the wrist node's frame;
  /// hand_betas the shape a gears rig records (a tool may drop it with the rest of the extras).
  Sequence task;
  /// #T by 48 when the wrist is a joint of a gears rig (nodes "<hand> wrist", "<hand> index1",
  /// …, as gears export --rig names them): the 16 joints' world positions, MANO order. Else
  /// empty. A tool may re-orient a rig's bones on import (Blender does) but keeps where they are.
  MatrixXfR rig_joints;
  /// False when task.side is only the default (no --side, no side recorded by a gears rig).
  bool side_known = false;
};

/// Reads `path`. Throws gears::Error naming the file and what is wrong (which node, which
/// accessor, the candidates to choose from). hand_rig.hpp's task_from_gltf turns a rig's joints
/// into the wrist's orientation.
GltfTask read_gltf_task(const std::string& path, const GltfTaskOptions& options = {});

}  // namespace gears
