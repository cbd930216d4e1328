/// @file
/// @brief The end-to-end synthesis pipeline.
#include "gears/synth/synthesize.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/mirror.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/json.hpp"
#include "gears/io/sequence_io.hpp"
#include "gears/nn/sensing.hpp"
#include "gears/train/training_data.hpp"

namespace fs = std::filesystem;

namespace gears {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Blending weight of frame i in a window of n: a triangle, so overlapping windows fade into
/// each other (never zero, so a frame covered by one window keeps its value).
float window_weight(int i, int n) {
  const float x = (i + 0.5f) / n;
  return std::max(1e-3f, 1.0f - std::abs(2.0f * x - 1.0f));
}

/// The relaxed hand's joints for each frame, placed on the wrist (no object within reach).
MatrixXfR relaxed_joints(const HandModel& hand, const Trajectory& wrist) {
  HandPose pose;
  pose.betas = Eigen::VectorXf::Zero(hand.num_betas());
  const Eigen::VectorXf mean = mean_hand_pose(hand);
  for (int k = 0; k < 15; ++k) pose.theta.row(k + 1) = mean.segment<3>(3 * k).transpose();
  const Points rest = pose_hand(hand, pose).joints;  // zero global pose: wrist frame = rest frame
  MatrixXfR out(wrist.size(), 63);
  for (int t = 0; t < wrist.size(); ++t)
    for (int k = 0; k < 21; ++k) {
      const Vec3d local = (rest.row(k) - rest.row(0)).transpose().cast<double>();
      out.block<1, 3>(t, 3 * k) = wrist.poses[t].apply(local).cast<float>().transpose();
    }
  return out;
}

}  // namespace

TriangleMesh task_mesh(const Sequence& task, const std::string& task_path) {
  if (task.has_embedded_mesh()) {
    TriangleMesh m;
    m.vertices = task.obj_verts;
    m.faces = task.obj_faces;
    m.validate();
    return m;
  }
  return TriangleMesh::load(resolve_obj_mesh(task_path, task));
}

Sequence read_task(const std::string& path) {
  if (fs::path(path).extension() != ".json") {
    Sequence s = read_sequence(path);
    return s;
  }
  const nlohmann::json j = load_json(path);
  auto rows = [&](const char* key) {
    GEARS_CHECK(j.contains(key) && j[key].is_array(), path, ": key '", key,
                "' must be an array of [x, y, z] rows");
    Points p(static_cast<Eigen::Index>(j[key].size()), 3);
    for (size_t t = 0; t < j[key].size(); ++t) {
      const auto& r = j[key][t];
      GEARS_CHECK(r.is_array() && r.size() == 3, path, ": key '", key, "' row ", t,
                  " must have 3 numbers");
      for (int c = 0; c < 3; ++c) p(static_cast<Eigen::Index>(t), c) = r[c].get<float>();
    }
    return p;
  };
  Sequence s;
  s.fps = get_or<double>(j, "fps", 30.0, path);
  s.side = get_or<std::string>(j, "side", "right", path);
  s.obj_mesh = get_or<std::string>(j, "obj_mesh", "", path);
  s.wrist_pos = rows("wrist_pos");
  s.wrist_orient = rows("wrist_orient");
  s.obj_transl = rows("obj_transl");
  s.obj_orient = rows("obj_orient");
  s.validate(path);
  return s;
}

Sequence synthesize(const Sequence& task, const TriangleMesh& mesh_in, Checkpoint& ckpt,
                    const HandModel& hand_in, const SynthesisOptions& options,
                    SynthesisTimings* timings) {
  const auto t_start = Clock::now();
  SynthesisTimings times;
  task.validate("task");
  for (int t = 0; t < task.num_frames(); ++t) {
    for (const Points* rot : {&task.wrist_orient, &task.obj_orient}) {
      GEARS_CHECK(rot->row(t).norm() < 1e3, "task: a rotation at frame ", t,
                  " is not a valid axis-angle vector");
    }
  }
  const ModelConfig& config = ckpt.model->config();
  const bool left = task.side == "left";
  // The network is a right-hand model: a left task is mirrored in x (DESIGN §3).
  const HandModel hand = hand_in.side == "right" ? hand_in : hand_in.mirrored();
  const TriangleMesh mesh = left ? mirror_mesh(mesh_in) : mesh_in;
  const Trajectory wrist = Trajectory::from_arrays(
      left ? mirror_points(task.wrist_pos) : task.wrist_pos,
      left ? mirror_axis_angles(task.wrist_orient) : task.wrist_orient, task.fps);
  const Trajectory object = Trajectory::from_arrays(
      left ? mirror_points(task.obj_transl) : task.obj_transl,
      left ? mirror_axis_angles(task.obj_orient) : task.obj_orient, task.fps);
  const int T = task.num_frames();
  const int W = options.window > 0 ? options.window : config.train.window;
  const int overlap = std::clamp(options.overlap >= 0 ? options.overlap : W / 2, 0, W - 1);
  const std::vector<int> starts = window_starts(T, W, W - overlap);

  // Sensors of every window (cube + trajectory), then both network halves batched.
  auto t0 = Clock::now();
  const ObjectSurfaces surfaces = make_object_surfaces(mesh, config, options.seed + 17);
  std::vector<WindowInputs> windows;
  for (int s : starts)
    windows.push_back(prepare_window(wrist, object, surfaces, s, W, config, options.seed));
  std::vector<const WindowInputs*> ptrs;
  for (const WindowInputs& w : windows) ptrs.push_back(&w);
  const Points rest = rest_skeleton(hand, Eigen::VectorXf::Zero(hand.num_betas()));
  const torch::Tensor rest_t = torch::from_blob(const_cast<float*>(rest.data()), {21, 3}).clone();
  times.sensors += since(t0);

  // No autograd for the networks (fitting below needs it back).
  auto no_grad = std::make_unique<torch::NoGradGuard>();
  ckpt.model->eval();
  const torch::Device device = parse_device(config.device);
  t0 = Clock::now();
  const torch::Tensor init =
      ckpt.model->init_forward(stack_cube(ptrs).to(device), stack_trajectory(ptrs).to(device));
  times.networks += since(t0);
  torch::Tensor joints = init;
  for (int it = 0; it < std::max(1, config.inference.refine_iterations); ++it) {
    t0 = Clock::now();
    const LocalSensing sensing = sense_locally(joints, ptrs, rest_t, config);
    times.ik_and_local += since(t0);
    t0 = Clock::now();
    joints = ckpt.model->refine_forward(sensing, joints);
    times.networks += since(t0);
  }

  no_grad.reset();

  // Blend the windows back into one sequence, in the world frame.
  MatrixXfR refined = MatrixXfR::Zero(T, 63), initial = MatrixXfR::Zero(T, 63);
  Eigen::VectorXf weight = Eigen::VectorXf::Zero(T);
  for (size_t w = 0; w < windows.size(); ++w) {
    const MatrixXfR r = joints_to_world(joints[w], windows[w].wrist);
    const MatrixXfR i0 = joints_to_world(init[w], windows[w].wrist);
    for (int i = 0; i < W && starts[w] + i < T; ++i) {
      const float a = window_weight(i, W);
      refined.row(starts[w] + i) += a * r.row(i);
      initial.row(starts[w] + i) += a * i0.row(i);
      weight[starts[w] + i] += a;
    }
  }
  for (int t = 0; t < T; ++t) refined.row(t) /= weight[t], initial.row(t) /= weight[t];

  // Out of reach: the relaxed hand rather than a guess from an empty sensor.
  const MeshQuery query(mesh);
  const MatrixXfR relaxed = relaxed_joints(hand, wrist);
  int out_of_reach = 0;
  for (int t = 0; t < T; ++t) {
    const Vec3 wrist_in_object = object.poses[t].inverse().apply(wrist.poses[t].t).cast<float>();
    if (query.unsigned_distance(wrist_in_object) > options.reach) {
      refined.row(t) = relaxed.row(t);
      ++out_of_reach;
    }
  }
  if (out_of_reach == T) {
    log_warn("synthesize: the wrist is never within " + std::to_string(options.reach) +
             " m of the object; the hand stays relaxed");
  } else if (out_of_reach > 0) {
    log_info("synthesize: " + std::to_string(out_of_reach) + " of " + std::to_string(T) +
             " frames out of reach use the relaxed hand");
  }

  Sequence out = task;
  out.joints = refined;
  out.joints_init = initial;
  if (options.fit) {
    t0 = Clock::now();
    const FitResult fit = fit_hand(hand, refined, options.fitting);
    times.fitting += since(t0);
    out.joints = fit.joints;
    out.hand_betas = fit.betas;
    out.hand_orient = fit.orient;
    out.hand_pose = fit.pose;
    out.hand_transl = fit.transl;
    // The wrist is an input, not a prediction: shift each frame so the fitted wrist joint
    // sits exactly on it (a translation moves every joint and vertex alike).
    for (int t = 0; t < T; ++t) {
      const Eigen::RowVector3f shift =
          wrist.poses[t].t.cast<float>().transpose() - out.joints.block<1, 3>(t, 0);
      out.hand_transl.row(t) += shift;
      for (int k = 0; k < 21; ++k) out.joints.block<1, 3>(t, 3 * k) += shift;
    }
    if (options.write_vertices) {
      out.verts.resize(T, 3 * hand.num_verts());
      for (int t = 0; t < T; ++t) {
        HandPose p;
        p.betas = fit.betas;
        p.theta.row(0) = fit.orient.row(t);
        for (int k = 0; k < 15; ++k) p.theta.row(k + 1) = fit.pose.block<1, 3>(t, 3 * k);
        p.transl = fit.transl.row(t).transpose();
        const Points v = pose_hand(hand, p).verts;
        out.verts.row(t) = Eigen::Map<const Eigen::RowVectorXf>(v.data(), v.size());
      }
    }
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
  times.total = since(t_start);
  if (timings) *timings = times;
  return out;
}

}  // namespace gears
