/// @file
/// @brief StreamingSynthesizer: offline synthesis's windows, run as soon as their inputs are
/// complete.
#include "gears/synth/streaming.hpp"

#include <algorithm>
#include <cmath>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/train/training_data.hpp"
#include "pipeline.hpp"

namespace gears {

struct StreamingSynthesizer::Impl {
  Checkpoint& ckpt;
  SynthesisOptions options;
  synth_detail::Scene scene;
  std::string side;
  int W = 0, S = 0, reach = 0, lookahead = 0;
  Trajectory wrist, object;    // scene frame, every frame pushed so far
  Points wrist_pos, wrist_aa;  // task frame, as pushed (for the output keys)
  Points obj_pos, obj_aa;      //
  MatrixXfR refined, initial;  // blended sums, grown as frames arrive
  Eigen::VectorXf weight;      //
  int next_window = 0;         // start of the next window to run = next_window · S
  int emitted = 0;
  bool finished = false;
  Eigen::VectorXf betas;         // of the first fitted chunk
  synth_detail::GraspHold hold;  // options.hold_grasp's run, across chunks
  SynthesisTimings times;

  Impl(const TriangleMesh& mesh, Checkpoint& c, const HandModel& hand, const std::string& s,
       double fps, const SynthesisOptions& o, int look)
      : ckpt(c),
        options(o),
        scene(
            synth_detail::make_scene(mesh, hand, s == "left", c.model->config(), o, o.hand_betas)),
        side(s) {
    GEARS_CHECK(s == "right" || s == "left",
                "streaming synthesis: side must be 'right' or 'left', got '", s, "'");
    GEARS_CHECK(fps > 0, "streaming synthesis: fps must be positive, got ", fps);
    const ModelConfig& config = c.model->config();
    const synth_detail::WindowPlan plan = synth_detail::window_plan(config, o);
    W = plan.length;
    S = plan.stride;
    const TrajectoryConfig& tc = config.trajectory;
    reach = static_cast<int>(std::ceil((tc.samples / 2) * tc.step * fps / tc.fps));
    GEARS_CHECK(look >= -1, "streaming synthesis: lookahead must be -1 (all) or at least 0, got ",
                look);
    lookahead = look < 0 ? reach : std::min(look, reach);
    wrist.fps = object.fps = fps;
  }

  int frames() const { return wrist.size(); }

  /// Runs the windows starting at `starts` and adds them into the blend.
  void run(const std::vector<int>& starts) {
    if (starts.empty()) return;
    synth_detail::add_windows(
        starts,
        synth_detail::run_windows(scene, ckpt, wrist, object, starts, W, options.seed, times), W,
        refined, initial, weight);
  }

  /// Frames [emitted, end) as an output chunk, fitted and converted back to the task's hand.
  Sequence emit(int end) {
    Sequence out;
    out.fps = wrist.fps;
    out.side = side;
    const int n = end - emitted;
    out.wrist_pos = wrist_pos.middleRows(emitted, n);
    out.wrist_orient = wrist_aa.middleRows(emitted, n);
    out.obj_transl = obj_pos.middleRows(emitted, n);
    out.obj_orient = obj_aa.middleRows(emitted, n);
    out.joints.resize(n, 63);
    out.joints_init.resize(n, 63);
    for (int r = 0; r < n; ++r) {
      out.joints.row(r) = refined.row(emitted + r) / weight[emitted + r];
      out.joints_init.row(r) = initial.row(emitted + r) / weight[emitted + r];
    }
    if (n == 0) return out;
    for (MatrixXfR* joints : {&out.joints, &out.joints_init})
      synth_detail::relax_out_of_reach(scene, wrist, object, emitted, options.reach, *joints);
    if (options.hold_grasp) hold.apply(wrist, object, emitted, out.joints, out.joints_init);
    // A known shape is held; else the first chunk's fitted shape is kept for the rest.
    const FitOptions fitting =
        with_known_shape(options.fitting, scene.betas.size() ? scene.betas : betas);
    const Eigen::VectorXf b =
        synth_detail::fit_and_finish(scene, wrist, object, emitted, options, fitting, out, times);
    if (betas.size() == 0) betas = b;
    emitted = end;
    return out;
  }
};

StreamingSynthesizer::StreamingSynthesizer(const TriangleMesh& mesh, Checkpoint& model,
                                           const HandModel& hand, const std::string& side,
                                           double fps, SynthesisOptions options, int lookahead)
    : m(std::make_unique<Impl>(mesh, model, hand, side, fps, options, lookahead)) {}

StreamingSynthesizer::~StreamingSynthesizer() = default;

Sequence StreamingSynthesizer::push(const RigidTransform& wrist, const RigidTransform& object) {
  Impl& s = *m;
  GEARS_CHECK(!s.finished, "streaming synthesis: push after finish()");
  const int t = s.frames();
  for (const auto& [p, what] : {std::pair{&wrist, "wrist"}, std::pair{&object, "object"}}) {
    GEARS_CHECK(is_plausible_position(p->t), "streaming synthesis: frame ", t, ": the ", what,
                " position (", p->t.transpose(), ") is not finite or beyond ±", kMaxSceneCoordinate,
                " m");
    GEARS_CHECK(is_rotation(p->R, 1e-3), "streaming synthesis: frame ", t, ": the ", what,
                " rotation is not orthonormal");
  }
  auto append = [t](Points& m3, const Vec3d& v) {
    m3.conservativeResize(t + 1, 3);
    m3.row(t) = v.cast<float>().transpose();
  };
  append(s.wrist_pos, wrist.t);
  append(s.wrist_aa, matrix_to_axis_angle(wrist.R));
  append(s.obj_pos, object.t);
  append(s.obj_aa, matrix_to_axis_angle(object.R));
  // The scene frame (mirrored for a left hand) from the same rows offline synthesis reads.
  const Trajectory w1 = synth_detail::scene_trajectory(s.scene, s.wrist_pos.bottomRows(1),
                                                       s.wrist_aa.bottomRows(1), s.wrist.fps);
  const Trajectory o1 = synth_detail::scene_trajectory(s.scene, s.obj_pos.bottomRows(1),
                                                       s.obj_aa.bottomRows(1), s.wrist.fps);
  s.wrist.poses.push_back(w1.poses[0]);
  s.object.poses.push_back(o1.poses[0]);
  s.refined.conservativeResize(t + 1, 63);
  s.initial.conservativeResize(t + 1, 63);
  s.weight.conservativeResize(t + 1);
  s.refined.row(t).setZero();
  s.initial.row(t).setZero();
  s.weight[t] = 0;

  // Window k is complete, features included, once frame k·S + W − 1 + reach is in (with a
  // shorter lookahead its features hold the newest pose for the frames beyond).
  std::vector<int> ready;
  while (s.next_window * s.S + s.W - 1 + s.lookahead <= t) ready.push_back(s.next_window++ * s.S);
  s.run(ready);
  // Final: frames before the next regular window's start, and before the earliest start the
  // last window (ending at the stream's end, T − W ≥ t + 1 − W) can have.
  const int end = std::min(s.next_window * s.S, std::max(0, t + 1 - s.W));
  return s.emit(std::max(s.emitted, end));
}

Sequence StreamingSynthesizer::finish() {
  Impl& s = *m;
  GEARS_CHECK(!s.finished, "streaming synthesis: finish() called twice");
  s.finished = true;
  const int T = s.frames();
  if (T == 0) return s.emit(0);
  // The windows offline synthesis would still run: the regular ones that fit, then one
  // ending at the last frame (training_data's window_starts).
  std::vector<int> rest;
  for (int start : window_starts(T, s.W, s.S))
    if (start >= s.next_window * s.S || (start % s.S != 0 && start > 0)) rest.push_back(start);
  s.run(rest);
  return s.emit(T);
}

int StreamingSynthesizer::frames_in() const {
  return m->frames();
}
int StreamingSynthesizer::frames_out() const {
  return m->emitted;
}
int StreamingSynthesizer::trajectory_reach() const {
  return m->reach;
}
int StreamingSynthesizer::lookahead() const {
  return m->lookahead;
}
int StreamingSynthesizer::latency_frames() const {
  // A frame waits for the last window covering it (W − 1 frames and the lookahead) and, since
  // the stream's last window may still cover it, until it is W frames old.
  return m->W - 1 + std::max(m->lookahead, 1);
}

}  // namespace gears
