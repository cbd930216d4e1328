/// @file
/// @brief End-to-end synthesis (DESIGN §1): hand and object trajectories and the object mesh
/// in, a grasping hand per frame out — cube sensor → JointInitNet → IK → joint-local sensor →
/// JointDisplacementNet over sliding windows → hand fitting (paper §3.1–3.4).
#pragma once

#include <memory>
#include <string>

#include "gears/core/sequence.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/fit_hand.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/nn/checkpoint.hpp"

namespace gears {

/// The longest synthesis window: temporal attention costs W² per joint, and 300 frames (10 s at
/// 30 fps) of 32 windows a batch take half a gigabyte; a longer task gets more windows.
constexpr int kMaxSynthesisWindow = 300;

struct SynthesisOptions {
  int window = 0;    ///< frames per window, 2 to kMaxSynthesisWindow (0: the training window)
  int overlap = -1;  ///< frames shared by neighbouring windows (−1: half a window)
  bool fit = true;   ///< fit the hand model to the joints (paper §3.4)
  bool write_vertices = false;  ///< also fill Sequence::verts
  /// The fit on the task's wrist (fit_hand_on_wrist); by default it holds the wrist's
  /// orientation (FitOptions::hold_wrist_orientation).
  FitOptions fitting;
  /// With fitting.w_penetration > 0: the mesh's penetration_field when the caller has it (eval
  /// keeps one per object); null: synthesis builds it (about 0.5 s for a 20 cm object).
  std::shared_ptr<const SdfGrid> penetration_field;
  uint64_t seed = 0;  ///< cube-sensor draws
  /// The known shape of the hand (as many values as the hand model has shape components):
  /// the JointInitNet's mean-hand joints are moved onto this hand's skeleton, the IK aligns
  /// to it and fitting keeps it. Empty: synthesize() takes the task's hand_betas when it has
  /// them (unless ignore_task_shape), else the shape is unknown and fitted (paper §3.4).
  Eigen::VectorXf hand_betas;
  bool ignore_task_shape = false;
  /// Beyond this distance (m) from the object surface a frame counts as out of reach: the
  /// hand takes its relaxed pose there instead of the network's guess.
  double reach = 0.25;
  /// Hold the grasp (not in the paper; off by default, as in every report before session 21):
  /// while the object keeps its pose in the wrist frame from frame to frame (within
  /// kHoldTolerance: a hand holding or carrying it), each frame's joints in the wrist frame
  /// (refined and initial alike) become the mean of that run's frames so far, so the fingers do
  /// not wander on a grasp whose inputs do not change. Causal, so streaming gives the same.
  bool hold_grasp = false;
  /// Log (info) how many frames were out of reach; eval, which synthesizes thousands of clips
  /// beside a progress bar, turns it off.
  bool log_reach = true;
  /// A progress bar over the windows (stderr) on a task long enough for several batches of
  /// them (about 500 frames and more).
  bool progress = false;
};

/// Seconds spent per stage of the last synthesize() call.
struct SynthesisTimings {
  double sensors = 0, networks = 0, ik_and_local = 0, fitting = 0, total = 0;
};

/// Synthesises the hand of `task` (its inputs: wrist and object trajectories, and hand_betas
/// when the hand's shape is known; other hand keys are ignored) with the object mesh `mesh`
/// (template frame). Left hands are mirrored to the right for the network and back. Returns the
/// task with joints, joints_init (the JointInitNet's joints, blended like joints; frames out of
/// reach hold the relaxed hand in both) and, when fitting, hand_betas/hand_orient/hand_pose/
/// hand_transl (and verts) filled.
Sequence synthesize(const Sequence& task, const TriangleMesh& mesh, Checkpoint& model,
                    const HandModel& hand, const SynthesisOptions& options = {},
                    SynthesisTimings* timings = nullptr);

/// Reads a task: a sequence .npz, a .json with the same keys (fps, side, obj_mesh,
/// obj_transl, obj_orient, wrist_pos, wrist_orient as arrays of rows), or an animated .glb or
/// .gltf scene (task_from_gltf with its default options).
Sequence read_task(const std::string& path);
/// The task's object in metres, after what `--mesh` and `--unit` of synthesize and bench do to
/// the task: a non-empty `mesh` (a file) replaces the task's mesh, an embedded one too; a
/// non-empty `unit` (m, cm, mm) becomes the task's obj_mesh_unit. `task_path` resolves a
/// relative obj_mesh (TriangleMesh::of_sequence).
TriangleMesh task_object(const std::string& task_path, Sequence& task, const std::string& mesh,
                         const std::string& unit);

}  // namespace gears
