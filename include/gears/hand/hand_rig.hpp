/// @file
/// @brief A sequence's hand as a skinned rig for glTF (`gears export --rig`): the joints and
/// their rotations rather than every vertex of every frame, which animation tools edit.
#pragma once

#include <string>

#include "gears/core/sequence.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/io/gltf_export.hpp"
#include "gears/io/gltf_task.hpp"

namespace gears {

/// The hand of `seq` (its hand_betas, hand_orient, hand_pose and hand_transl) on `model` as a
/// skinned rig: the shaped rest mesh and its 16 joints, four joints per vertex (glTF's four
/// influences), and every frame's joint rotations and translation. A vertex the model gives more
/// than four joints gets the four, and their weights, that skin it closest to the model over the
/// clip's poses and poses drawn within the joint limits (least squares, w ≥ 0, Σ w = 1). Linear
/// blend skinning cannot hold pose blend shapes; a model with them (MANO) poses a little
/// differently, and so does a vertex with more than four joints: `rig_deviation` measures by how
/// much. Throws gears::Error when `seq` has no hand pose or its shape has more components than the
/// model.
SkinnedHandTrack hand_rig(const HandModel& model, const Sequence& seq, const std::string& name);

/// The task of an animated glTF scene (read_gltf_task), with the wrist's orientation of a gears
/// rig (joints named "<hand> wrist", "<hand> index1", …) the palm's rotation (palm_rotation,
/// paper Eq. 3) from the open hand's rest skeleton of the task's side (and of the shape the rig
/// records, else the mean) to where the rig's
/// knuckles are, not the wrist node's frame: a tool that re-orients bones on import (Blender's
/// glTF importer does) changes a joint's frame but not its place. Any other wrist node's frame
/// is taken as it is.
Sequence task_from_gltf(const std::string& path, const GltfTaskOptions& options = {});

/// The largest distance (m) over frames and vertices between `rig`'s skinned vertices and
/// `verts` (#T by 3V), the hand model's own (pose_hand_motion of the same sequence).
float rig_deviation(const SkinnedHandTrack& rig, const MatrixXfR& verts);

}  // namespace gears
