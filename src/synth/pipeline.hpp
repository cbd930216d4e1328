/// @file
/// @brief The stages of synthesis shared by the offline synthesize() and the streaming
/// Synthesizer: a task made right-handed, the networks over windows, window blending, the
/// out-of-reach rule, and fitting + conversion back to the task's hand.
#pragma once

#include <memory>
#include <vector>

#include "gears/core/sequence.hpp"
#include "gears/core/trajectory.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/nn/sensing.hpp"
#include "gears/synth/synthesize.hpp"

namespace gears::synth_detail {

/// What every window of one task shares, in the right-handed frame the network works in
/// (a left task is mirrored in x, DESIGN §3).
struct Scene {
  bool left = false;
  HandModel hand;     ///< right hand
  TriangleMesh mesh;  ///< template frame, mirrored for a left task
  ObjectSurfaces surfaces;
  torch::Tensor rest;                ///< [21,3] rest skeleton the IK aligns to
  std::unique_ptr<MeshQuery> query;  ///< distance to the object, for the out-of-reach rule
  Points relaxed;                    ///< 21 by 3: the relaxed hand's joints in the wrist frame
  /// The known hand shape (SynthesisOptions::hand_betas) and its rest skeleton (21 by 3);
  /// both empty when the shape is unknown (the network's mean hand, the shape is fitted).
  Eigen::VectorXf betas;
  Points hand_rest;
  /// The object's signed-distance field for the fit's penetration term (null when it is off).
  std::shared_ptr<const SdfGrid> penetration;
};

/// `betas`: the known hand shape, or empty. With the fit's penetration term on (options.fit and
/// options.fitting.w_penetration > 0), Scene::penetration is options.penetration_field
/// (mirrored for a left task), else built from the scene's mesh.
Scene make_scene(const TriangleMesh& mesh, const HandModel& hand, bool left,
                 const ModelConfig& config, const SynthesisOptions& options,
                 const Eigen::VectorXf& betas = {});

/// A wrist or object trajectory given in the task's frame, in the scene's (right-handed) frame.
Trajectory scene_trajectory(const Scene& scene, const Points& transl, const Points& orient,
                            double fps);

/// World joints (#W by 63 each) of the windows starting at `starts`, W frames long: the
/// JointInitNet joints (on the scene's hand when its shape is known) and the refined ones. Frames
/// past the trajectories' end repeat the last.
struct WindowJoints {
  std::vector<MatrixXfR> init, refined;
};
/// Windows run through the networks together, at most (bounds memory on long tasks).
constexpr size_t kWindowsPerBatch = 32;
/// `progress`: a bar over the windows on stderr when they take more than one batch.
WindowJoints run_windows(const Scene& scene, Checkpoint& ckpt, const Trajectory& wrist,
                         const Trajectory& object, const std::vector<int>& starts, int W,
                         uint64_t seed, SynthesisTimings& times, bool progress = false);

/// Window length W and stride S = W − overlap of a synthesis (defaults: the model's training
/// window, half of it shared).
struct WindowPlan {
  int length = 0, stride = 0;
};
WindowPlan window_plan(const ModelConfig& config, const SynthesisOptions& options);

/// Window blending: adds each window's joints, weighted by a triangle over its frames (never
/// zero), into running sums #T by 63 and their weights #T, for the frames below refined.rows().
/// A frame's blended joints are its sum divided by its weight.
void add_windows(const std::vector<int>& starts, const WindowJoints& joints, int W,
                 MatrixXfR& refined, MatrixXfR& initial, Eigen::VectorXf& weight);

/// Replaces the joints of frames whose wrist is farther than `reach` from the object by the
/// relaxed hand. Rows of `joints` are frames first_frame, first_frame + 1, … of the
/// trajectories. Returns how many frames it replaced.
int relax_out_of_reach(const Scene& scene, const Trajectory& wrist, const Trajectory& object,
                       int first_frame, double reach, MatrixXfR& joints);

/// How far the object's pose in the wrist frame may move between two frames of one held run
/// (SynthesisOptions::hold_grasp): 0.5 mm and 0.5°.
constexpr double kHoldTranslation = 0.5e-3, kHoldRotation = 0.5 * M_PI / 180;

/// SynthesisOptions::hold_grasp over frames that come in order, in one call or several (the
/// streaming chunks): a run is the frames from one whose object pose in the wrist frame equals
/// the previous frame's (within the tolerances) up to the last that still does; in a run, each
/// frame's joints in its wrist frame become the mean of the run's network joints so far.
class GraspHold {
 public:
  /// Rows of `refined` and `initial` are frames first_frame, first_frame + 1, … of the
  /// trajectories; calls must continue where the previous one stopped.
  void apply(const Trajectory& wrist, const Trajectory& object, int first_frame, MatrixXfR& refined,
             MatrixXfR& initial);

 private:
  bool held_with_previous(const Trajectory& wrist, const Trajectory& object, int t) const;
  int m_run = 0;                               ///< frames of the current run so far (0: none)
  torch::Tensor m_refined_sum, m_initial_sum;  ///< their joints in the wrist frame, [21, 3] double
};

/// Fits the hand to out.joints (when options.fit), puts the fitted wrist on the input wrist,
/// adds vertices when asked, and converts back to a left hand for a left task. `out` holds
/// the frames first_frame… of `wrist` and `object` (scene frame) with joints and joints_init
/// filled. Returns the fitted shape (empty without fitting).
Eigen::VectorXf fit_and_finish(const Scene& scene, const Trajectory& wrist,
                               const Trajectory& object, int first_frame,
                               const SynthesisOptions& options, const FitOptions& fitting,
                               Sequence& out, SynthesisTimings& times);

}  // namespace gears::synth_detail
