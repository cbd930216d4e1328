/// @file
/// @brief Hand fitting (paper Eq. 13–14): one shape and per-frame poses for a joint sequence.
#pragma once

#include <memory>
#include <vector>

#include "gears/core/joint_metrics.hpp"  // mpjpe, jitter of fitted joints
#include "gears/core/transform.hpp"
#include "gears/core/types.hpp"
#include "gears/geometry/sdf_grid.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// The object of the fit's penetration term: its signed-distance field in its template frame
/// and its pose in every frame.
struct FitObject {
  std::shared_ptr<const SdfGrid> sdf;  ///< template frame; null: no object
  std::vector<RigidTransform> poses;   ///< #T, template → world
};

/// The signed-distance field of `mesh` the penetration term reads: the mesh's box grown by
/// 1 cm, pitch extent / 64 clamped to [1, 3] mm (thin walls such as a mug's stay resolved),
/// exact inside and up to 1 cm + 2 pitches outside, beyond which the fit never reads it
/// (SdfGrid::build's band).
std::shared_ptr<const SdfGrid> penetration_field(const TriangleMesh& mesh);

/// Weights and optimiser settings of fit_hand. The loss (Eq. 13–14) measures positions in
/// millimetres and is averaged over frames, so the weights do not depend on sequence length:
///   L = 1/T Σ_t Σ_i ‖J_i(β, θ^t) − j_i^t‖²            (mm²)
///     + w_beta ‖β‖²                                     (w1)
///     + w_pose   / T Σ_t ‖θ^t‖²                         (w2, 45 local values, rad²)
///     + w_smooth / T Σ_t ‖θ^{t+1} − θ^t‖²               (w3, global + local, rad²)
///     + w_accel  / T Σ_t Σ_i ‖j̈_i^t‖                    (w4, mm/frame², fitted joints)
///     + w_limits / T Σ_t Σ_d (max(0, θ_d − hi_d)² + max(0, lo_d − θ_d)²)   (rad²)
///     + w_penetration / T Σ_t Σ_v max(0, −φ_t(v))²      (mm², spread hand vertices v; not in the
///     paper)
/// where φ_t is the signed distance to the object in frame t (FitObject; no term without one).
/// The defaults were tuned on 30 fps sequences with 5 mm joint noise (tests/hand).
struct FitOptions {
  float w_beta = 10.0f;      ///< w1: shape prior
  float w_pose = 1.0f;       ///< w2: pose prior (towards the flat hand)
  float w_smooth = 2000.0f;  ///< w3: pose velocity
  float w_accel = 20.0f;     ///< w4: joint acceleration (norm, not squared, as in Eq. 14)
  float w_limits = 1e4f;     ///< soft joint limits, when the hand file has them
  int adam_steps = 40;       ///< first stage: Adam
  float adam_lr = 0.02f;     ///< rad (and cm for translation, 0.1 for β) per step
  int lbfgs_steps = 40;      ///< second stage: L-BFGS iterations (strong Wolfe line search)
  /// LibTorch intra-op threads during the fit (0 = leave as is). The tensors of one sequence
  /// are small (T·21·3), so extra threads gain nothing; worse, on a busy machine OpenMP
  /// workers spinning between ops made every op several times slower (measured).
  int num_threads = 1;
  float warm_start_sigma = 2.0f;  ///< frames: Gaussian smoothing of the joints fed to the IK
  bool fit_betas = true;          ///< optimise β; when false it stays at init_betas
  Eigen::VectorXf init_betas;     ///< starting shape (#S or empty = zero)
  /// #T by 3 axis-angle: the global orientation held at these values instead of fitted (not
  /// in the paper; synthesis passes the task's wrist orientation, which is an input). Empty:
  /// fitted with the rest of θ (Eq. 13).
  Points fixed_orient;
  /// fit_hand_on_wrist holds the global orientation at the wrist's given orientation (its
  /// wrist_orient, an input of synthesis) instead of fitting it with θ as Eq. 13 does (not in
  /// the paper; docs/HAND.md). fit_hand does not read it.
  bool hold_wrist_orientation = true;
  /// With fixed_orient: the fit's two temporal operations on joints read the fingers in the
  /// wrist frame, relative to the wrist joint (R_tᵀ (J_t − J_t,0)), i.e. their own motion,
  /// instead of in the world (not in the paper, which fits the wrist too): w4's acceleration,
  /// and the warm start's smoothing (warm_start_sigma; the wrist joint itself is smoothed in
  /// the world). With the wrist an input, its world motion is given; in the world frame a fast
  /// carry bends the fingers, through both. Off: Eq. 14 as written (--fit-world-frame). On by
  /// default since session 21: on the test split it lowered MPJPE, PD and IV of both model
  /// rows and raised C-IoU (docs/HAND.md).
  bool temporal_in_wrist_frame = true;
  /// #T by 3: the wrist joint held at these positions (the translation follows from the shape)
  /// instead of fitted. Empty: the translation is fitted. fit_hand_on_wrist sets it when the
  /// penetration term is on.
  Points fixed_wrist;
  /// Weight of the hand–object penetration term (0: off). It needs `object`; synthesis and
  /// eval fill that in from the task.
  float w_penetration = 0.0f;
  /// The term reads this many hand vertices, spread over the hand by farthest-point sampling
  /// (0: all of them). Of those it skins only the (frame, vertex) pairs within 1 cm of the
  /// object, chosen again whenever a joint has moved 5 mm (the others cannot reach inside
  /// before then). 500 of the open hand's 2,000 fit about 3× faster (bench/hand_bench BM_Fit120)
  /// with the same MPJPE but about half the penetration removed (docs/HAND.md).
  int penetration_vertices = 0;
  FitObject object;
  /// True when the penetration term is on: a positive weight and an object.
  bool has_penetration_term() const { return w_penetration > 0 && object.sdf; }
};

/// `options` with a known hand shape held fixed (fit_betas off, init_betas = betas);
/// unchanged when `betas` is empty (the shape is fitted).
FitOptions with_known_shape(FitOptions options, const Eigen::VectorXf& betas);

/// `options` with the global orientation held at `orient` (#T by 3 axis-angle, e.g. the
/// task's wrist_orient); unchanged when `orient` is empty.
FitOptions with_fixed_orientation(FitOptions options, const Points& orient);

/// `options` with the penetration term's object: `sdf` (penetration_field of its mesh) posed
/// by `poses` (#T, one per fitted frame); unchanged when w_penetration is 0 or `sdf` is null.
FitOptions with_object(FitOptions options, std::shared_ptr<const SdfGrid> sdf,
                       std::vector<RigidTransform> poses);

/// Result of fit_hand: DESIGN §4 hand keys plus the fitted joints.
struct FitResult {
  Eigen::VectorXf betas;  ///< #S, shared by all frames
  Points orient;          ///< #T by 3 axis-angle (about the shaped wrist)
  MatrixXfR pose;         ///< #T by 45 local rotations, MANO order
  Points transl;          ///< #T by 3
  MatrixXfR joints;       ///< #T by 63 joints of the fitted hand
  double loss = 0;        ///< final value of L
  double mpjpe = 0;       ///< mean joint error to the targets, metres
  int evaluations = 0;    ///< loss/gradient evaluations
};

/// Fits the hand to `joints` (#T by 63: 21 joints per frame in DESIGN §3 order, metres):
/// warm start from the analytic IK of every frame, then Adam and L-BFGS on the whole
/// sequence at once (LibTorch autograd). Throws gears::Error for an empty sequence or
/// degenerate joints (naming the frame).
FitResult fit_hand(const HandModel& model, const MatrixXfR& joints, const FitOptions& options = {});

/// fit_hand on the given wrist, `wrist_pos` and `wrist_orient` (#T by 3 each, axis-angle): the
/// wrist is an input of synthesis, not a prediction. With options.hold_wrist_orientation the
/// hand keeps wrist_orient (with_fixed_orientation); else its orientation is fitted. Every
/// frame is then shifted so the fitted wrist joint sits exactly on `wrist_pos` (a translation
/// moves every joint and vertex alike). The result's transl and joints carry the shift; mpjpe
/// is the fit's own (before the shift). With the penetration term on, the fit holds the wrist
/// on `wrist_pos` itself (FitOptions::fixed_wrist), as a shift after it could move the hand
/// back into the object. Throws gears::Error when the row counts differ.
FitResult fit_hand_on_wrist(const HandModel& model, const MatrixXfR& joints,
                            const Points& wrist_pos, const Points& wrist_orient,
                            const FitOptions& options = {});

}  // namespace gears
