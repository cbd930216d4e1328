/// @file
/// @brief The synthesis stages shared by synthesize() and the streaming Synthesizer.
#include "pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "gears/core/error.hpp"
#include "gears/core/progress.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/mirror.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/hand/torch_ik.hpp"

namespace gears::synth_detail {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The relaxed hand's joints in its wrist frame (no object within reach); `betas` empty: the
/// mean shape.
Points relaxed_wrist_joints(const HandModel& hand, const Eigen::VectorXf& betas) {
  // Zero global pose: the wrist frame is the rest frame, shifted to the wrist joint.
  Points joints = pose_hand(hand, relaxed_hand_pose(hand, betas)).joints;
  const Eigen::RowVector3f wrist = joints.row(0);
  joints.rowwise() -= wrist;
  return joints;
}

/// Blending weight of frame i in a window of n frames: a triangle, so overlapping windows
/// fade into each other (never zero, so a frame covered by one window keeps its value).
float window_weight(int i, int n) {
  const float x = (i + 0.5f) / n;
  return std::max(1e-3f, 1.0f - std::abs(2.0f * x - 1.0f));
}

}  // namespace

WindowPlan window_plan(const ModelConfig& config, const SynthesisOptions& options) {
  GEARS_CHECK(options.window == 0 || (options.window >= 2 && options.window <= kMaxSynthesisWindow),
              "window: ", options.window, " frames; give 2 to ", kMaxSynthesisWindow,
              " frames, or 0 for the model's training window (", config.train.window, ")");
  WindowPlan p;
  p.length = options.window > 0 ? options.window : config.train.window;
  GEARS_CHECK(options.overlap >= -1 && options.overlap < p.length, "overlap: ", options.overlap,
              " frames; windows of ", p.length, " frames can share 0 to ", p.length - 1,
              " (or -1: half a window)");
  const int overlap = options.overlap >= 0 ? options.overlap : p.length / 2;
  p.stride = p.length - overlap;
  return p;
}

void add_windows(const std::vector<int>& starts, const WindowJoints& joints, int W,
                 MatrixXfR& refined, MatrixXfR& initial, Eigen::VectorXf& weight) {
  const int T = static_cast<int>(refined.rows());
  for (size_t w = 0; w < starts.size(); ++w)
    for (int i = 0; i < W && starts[w] + i < T; ++i) {
      const float a = window_weight(i, W);
      refined.row(starts[w] + i) += a * joints.refined[w].row(i);
      initial.row(starts[w] + i) += a * joints.init[w].row(i);
      weight[starts[w] + i] += a;
    }
}

Scene make_scene(const TriangleMesh& mesh, const HandModel& hand, bool left,
                 const ModelConfig& config, const SynthesisOptions& options,
                 const Eigen::VectorXf& betas) {
  GEARS_CHECK(betas.size() == 0 || betas.size() == hand.num_betas(), "the hand shape has ",
              betas.size(), " values (hand_betas) but the hand model has ", hand.num_betas(),
              " shape components");
  for (Eigen::Index i = 0; i < betas.size(); ++i)
    GEARS_CHECK(std::isfinite(betas[i]), "hand_betas[", i, "] is not finite");
  Scene s;
  s.left = left;
  s.hand = hand.side == "right" ? hand : hand.mirrored();
  s.mesh = left ? mirror_mesh(mesh) : mesh;
  s.surfaces = make_object_surfaces(s.mesh, config, options.seed + 17);
  s.rest = rest_skeleton_tensor(s.hand);
  s.query = std::make_unique<MeshQuery>(s.mesh);
  s.betas = betas;
  if (betas.size()) s.hand_rest = rest_skeleton(s.hand, betas);
  s.relaxed = relaxed_wrist_joints(s.hand, betas);
  if (options.fit && options.fitting.w_penetration > 0) {
    const auto& given = options.penetration_field;
    if (!given)
      s.penetration = penetration_field(s.mesh);
    else
      s.penetration = left ? std::make_shared<const SdfGrid>(given->mirrored_x()) : given;
  }
  return s;
}

Trajectory scene_trajectory(const Scene& scene, const Points& transl, const Points& orient,
                            double fps) {
  return Trajectory::from_arrays(scene.left ? mirror_points(transl) : transl,
                                 scene.left ? mirror_axis_angles(orient) : orient, fps);
}

namespace {

/// run_windows for the windows starting at `starts`, all in one batch, appended to `out`.
void run_window_batch(const Scene& scene, Checkpoint& ckpt, const Trajectory& wrist,
                      const Trajectory& object, const std::vector<int>& starts, int W,
                      uint64_t seed, SynthesisTimings& times, WindowJoints& out) {
  const ModelConfig& config = ckpt.model->config();
  // Sensors of every window (cube + trajectory), then both network halves batched.
  auto t0 = Clock::now();
  std::vector<WindowInputs> windows;
  for (int s : starts) {
    windows.push_back(prepare_window(wrist, object, scene.surfaces, s, W, config, seed));
    windows.back().rest = scene.hand_rest;
  }
  std::vector<const WindowInputs*> ptrs;
  for (const WindowInputs& w : windows) ptrs.push_back(&w);
  times.sensors += since(t0);

  torch::NoGradGuard no_grad;  // fitting, later, needs autograd back
  ckpt.model->eval();
  const torch::Device device = parse_device(config.device);
  t0 = Clock::now();
  const torch::Tensor mean_hand =
      ckpt.model->init_forward(stack_cube(ptrs).to(device), stack_trajectory(ptrs).to(device));
  times.networks += since(t0);
  t0 = Clock::now();
  const torch::Tensor init = retarget_to_hands(mean_hand, ptrs, scene.rest);
  times.ik_and_local += since(t0);
  torch::Tensor joints = init;
  for (int it = 0; it < std::max(1, config.inference.refine_iterations); ++it) {
    t0 = Clock::now();
    const LocalSensing sensing = sense_locally(joints, ptrs, scene.rest, config);
    times.ik_and_local += since(t0);
    t0 = Clock::now();
    joints = ckpt.model->refine_forward(sensing, joints);
    times.networks += since(t0);
  }
  for (size_t w = 0; w < windows.size(); ++w) {
    out.init.push_back(joints_to_world(init[static_cast<int64_t>(w)], windows[w].wrist));
    out.refined.push_back(joints_to_world(joints[static_cast<int64_t>(w)], windows[w].wrist));
  }
}

}  // namespace

WindowJoints run_windows(const Scene& scene, Checkpoint& ckpt, const Trajectory& wrist,
                         const Trajectory& object, const std::vector<int>& starts, int W,
                         uint64_t seed, SynthesisTimings& times, bool progress) {
  // Batches of kWindowsPerBatch windows: memory stays bounded on long tasks (all 200 windows of
  // 3,000 frames at once took 760 MB, most of it the joint-local sensor and attention).
  WindowJoints out;
  std::unique_ptr<ProgressBar> bar;
  if (progress && starts.size() > kWindowsPerBatch)
    bar = std::make_unique<ProgressBar>(static_cast<int64_t>(starts.size()), "synthesize", "win");
  for (size_t first = 0; first < starts.size(); first += kWindowsPerBatch) {
    const size_t last = std::min(starts.size(), first + kWindowsPerBatch);
    const std::vector<int> batch(starts.begin() + static_cast<std::ptrdiff_t>(first),
                                 starts.begin() + static_cast<std::ptrdiff_t>(last));
    run_window_batch(scene, ckpt, wrist, object, batch, W, seed, times, out);
    if (bar) bar->tick(static_cast<int64_t>(batch.size()));
  }
  if (bar) bar->finish();
  return out;
}

int relax_out_of_reach(const Scene& scene, const Trajectory& wrist, const Trajectory& object,
                       int first_frame, double reach, MatrixXfR& joints) {
  int replaced = 0;
  for (Eigen::Index r = 0; r < joints.rows(); ++r) {
    const int t = first_frame + static_cast<int>(r);
    const Vec3 wrist_in_object = object.poses[t].inverse().apply(wrist.poses[t].t).cast<float>();
    if (scene.query->unsigned_distance(wrist_in_object) <= reach) continue;
    for (int k = 0; k < 21; ++k) {
      const Vec3d local = scene.relaxed.row(k).transpose().cast<double>();
      joints.block<1, 3>(r, 3 * k) = wrist.poses[t].apply(local).cast<float>().transpose();
    }
    ++replaced;
  }
  return replaced;
}

bool GraspHold::held_with_previous(const Trajectory& wrist, const Trajectory& object, int t) const {
  if (t == 0) return false;
  const RigidTransform now = wrist.poses[t].inverse() * object.poses[t];
  const RigidTransform before = wrist.poses[t - 1].inverse() * object.poses[t - 1];
  return (now.t - before.t).norm() <= kHoldTranslation &&
         geodesic_distance(now.R, before.R) <= kHoldRotation;
}

void GraspHold::apply(const Trajectory& wrist, const Trajectory& object, int first_frame,
                      MatrixXfR& refined, MatrixXfR& initial) {
  const std::vector<RigidTransform> poses(wrist.poses.begin() + first_frame,
                                          wrist.poses.begin() + first_frame + refined.rows());
  // The joints in their wrist frames [rows, 21, 3]; a held row becomes its run's mean so far.
  torch::Tensor local_refined = joints_to_wrist_frame(refined, poses);
  torch::Tensor local_initial = joints_to_wrist_frame(initial, poses);
  std::vector<Eigen::Index> held;
  for (Eigen::Index r = 0; r < refined.rows(); ++r) {
    if (!held_with_previous(wrist, object, first_frame + static_cast<int>(r))) {
      m_run = 0;
      continue;
    }
    if (m_run++ == 0)
      m_refined_sum = torch::zeros({21, 3}, torch::kFloat64), m_initial_sum = m_refined_sum.clone();
    m_refined_sum += local_refined[r];
    m_initial_sum += local_initial[r];
    local_refined[r] = m_refined_sum / m_run;
    local_initial[r] = m_initial_sum / m_run;
    held.push_back(r);
  }
  if (held.empty()) return;
  const MatrixXfR held_refined = joints_to_world(local_refined, poses);
  const MatrixXfR held_initial = joints_to_world(local_initial, poses);
  for (Eigen::Index r : held) {
    refined.row(r) = held_refined.row(r);
    initial.row(r) = held_initial.row(r);
  }
}

Eigen::VectorXf fit_and_finish(const Scene& scene, const Trajectory& wrist,
                               const Trajectory& object, int first_frame,
                               const SynthesisOptions& options, const FitOptions& fitting,
                               Sequence& out, SynthesisTimings& times) {
  const HandModel& hand = scene.hand;
  const bool left = scene.left;
  const int T = static_cast<int>(out.joints.rows());
  Eigen::VectorXf betas;
  if (options.fit) {
    const auto t0 = Clock::now();
    // The wrist of the scene (so the right hand's for a mirrored left task).
    Points wrist_pos(T, 3), wrist_orient(T, 3);
    for (int t = 0; t < T; ++t) {
      wrist_pos.row(t) = wrist.poses[first_frame + t].t.cast<float>().transpose();
      wrist_orient.row(t) =
          matrix_to_axis_angle(wrist.poses[first_frame + t].R).cast<float>().transpose();
    }
    const FitOptions fit_options =
        with_object(fitting, scene.penetration,
                    {object.poses.begin() + first_frame, object.poses.begin() + first_frame + T});
    const FitResult fit = fit_hand_on_wrist(hand, out.joints, wrist_pos, wrist_orient, fit_options);
    times.fitting += since(t0);
    out.joints = fit.joints;
    out.hand_betas = fit.betas;
    betas = fit.betas;
    out.hand_orient = fit.orient;
    out.hand_pose = fit.pose;
    out.hand_transl = fit.transl;  // with the shift onto the wrist
    if (options.write_vertices)
      out.verts = pose_hand_motion(hand, fit.betas, fit.orient, fit.pose, out.hand_transl).verts;
  }
  if (left) {
    // Back to the left hand: joints and vertices mirror in x; hand parameters convert for the
    // left model (mirror.hpp).
    auto mirror_x = [](MatrixXfR& m) {
      for (Eigen::Index c = 0; c < m.cols(); c += 3) m.col(c) *= -1.0f;
    };
    mirror_x(out.joints);
    mirror_x(out.joints_init);
    if (out.verts.rows()) mirror_x(out.verts);
    if (out.has_hand_pose()) {
      const HandModel left_hand = hand.mirrored();
      for (int t = 0; t < T; ++t) {
        const Vec3 tr = out.hand_transl.row(t).transpose();
        out.hand_transl.row(t) = mirror_transl(tr, out.hand_betas, hand, left_hand).transpose();
        out.hand_pose.row(t) =
            mirror_pose(Eigen::VectorXf(out.hand_pose.row(t).transpose())).transpose();
      }
      out.hand_orient = mirror_axis_angles(out.hand_orient);
    }
  }
  return betas;
}

}  // namespace gears::synth_detail
