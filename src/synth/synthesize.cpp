/// @file
/// @brief The end-to-end synthesis pipeline.
#include "gears/synth/synthesize.hpp"

#include "pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/paths.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/mirror.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/hand/hand_rig.hpp"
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

}  // namespace

Sequence read_task(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".glb" || ext == ".gltf") return task_from_gltf(path);
  GEARS_CHECK(ext == ".json" || ext == ".npz", path,
              ": a task is a sequence .npz, a .json with the same keys, or an animated .glb or "
              ".gltf scene (README, \"Your own scene\")");
  if (ext != ".json") return read_sequence(path);
  const nlohmann::json j = load_json(path);
  check_known_keys(j,
                   {"fps", "side", "obj_mesh", "obj_mesh_unit", "obj_transl", "obj_orient",
                    "wrist_pos", "wrist_orient", "hand_betas"},
                   path);
  auto rows = [&](const char* key) {
    GEARS_CHECK(j.contains(key), path, ": required key '", key,
                "' is missing; give one [x, y, z] row per frame");
    GEARS_CHECK(j[key].is_array(), path, ": key '", key, "' must be an array of [x, y, z] rows");
    Points p(static_cast<Eigen::Index>(j[key].size()), 3);
    for (size_t t = 0; t < j[key].size(); ++t) {
      const auto r = json_triple(j[key][t], std::string(key) + "[" + std::to_string(t) + "]", path);
      for (int c = 0; c < 3; ++c) p(static_cast<Eigen::Index>(t), c) = static_cast<float>(r[c]);
    }
    return p;
  };
  GEARS_CHECK(j.contains("obj_mesh"), path,
              ": required key 'obj_mesh' is missing; name the object's mesh file (relative to "
              "the task)");
  Sequence s;
  s.fps = get_or<double>(j, "fps", 30.0, path);
  s.side = get_or<std::string>(j, "side", "right", path);
  s.obj_mesh = get_or<std::string>(j, "obj_mesh", "", path);
  s.obj_mesh_unit = get_or<std::string>(j, "obj_mesh_unit", "m", path);
  s.wrist_pos = rows("wrist_pos");
  s.wrist_orient = rows("wrist_orient");
  s.obj_transl = rows("obj_transl");
  s.obj_orient = rows("obj_orient");
  // Optional: the hand's known shape.
  const std::vector<float> betas = get_or<std::vector<float>>(j, "hand_betas", {}, path);
  s.hand_betas =
      Eigen::Map<const Eigen::VectorXf>(betas.data(), static_cast<Eigen::Index>(betas.size()));
  s.validate(path);
  return s;
}

TriangleMesh task_object(const std::string& task_path, Sequence& task, const std::string& mesh,
                         const std::string& unit) {
  if (!unit.empty()) task.obj_mesh_unit = unit;
  if (!mesh.empty()) {
    std::error_code ec;
    GEARS_CHECK(fs::is_regular_file(mesh, ec), "--mesh ", mesh,
                fs::exists(mesh, ec) ? ": is not a file" : ": no such file; check the path");
    task.obj_mesh = fs::absolute(mesh).string();
    task.obj_verts.resize(0, 3);
    task.obj_faces.resize(0, 3);
  }
  return TriangleMesh::of_sequence(task_path, task);
}

Sequence synthesize(const Sequence& task, const TriangleMesh& mesh_in, Checkpoint& ckpt,
                    const HandModel& hand_in, const SynthesisOptions& options,
                    SynthesisTimings* timings) {
  const auto t_start = Clock::now();
  SynthesisTimings times;
  task.validate("task");
  for (int t = 0; t < task.num_frames(); ++t) {
    for (const auto& [rot, key] :
         {std::pair{&task.wrist_orient, "wrist_orient"}, std::pair{&task.obj_orient, "obj_orient"}})
      GEARS_CHECK(rot->row(t).norm() < 1e3, "task: key '", key, "' at frame ", t, " is ",
                  rot->row(t).norm(),
                  " rad long; an axis-angle vector is its angle (rad) times its unit axis");
  }
  const ModelConfig& config = ckpt.model->config();
  const Eigen::VectorXf& betas =
      options.hand_betas.size() || options.ignore_task_shape ? options.hand_betas : task.hand_betas;
  const synth_detail::Scene scene =
      synth_detail::make_scene(mesh_in, hand_in, task.side == "left", config, options, betas);
  const Trajectory wrist =
      synth_detail::scene_trajectory(scene, task.wrist_pos, task.wrist_orient, task.fps);
  const Trajectory object =
      synth_detail::scene_trajectory(scene, task.obj_transl, task.obj_orient, task.fps);
  const int T = task.num_frames();
  const synth_detail::WindowPlan plan = synth_detail::window_plan(config, options);
  const std::vector<int> starts = window_starts(T, plan.length, plan.stride);
  const synth_detail::WindowJoints windows = synth_detail::run_windows(
      scene, ckpt, wrist, object, starts, plan.length, options.seed, times, options.progress);

  // Blend the windows back into one sequence, in the world frame.
  MatrixXfR refined = MatrixXfR::Zero(T, 63), initial = MatrixXfR::Zero(T, 63);
  Eigen::VectorXf weight = Eigen::VectorXf::Zero(T);
  synth_detail::add_windows(starts, windows, plan.length, refined, initial, weight);
  for (int t = 0; t < T; ++t) refined.row(t) /= weight[t], initial.row(t) /= weight[t];

  // Out of reach: the relaxed hand rather than a guess from an empty sensor.
  const int out_of_reach =
      synth_detail::relax_out_of_reach(scene, wrist, object, 0, options.reach, refined);
  synth_detail::relax_out_of_reach(scene, wrist, object, 0, options.reach, initial);
  if (options.hold_grasp) synth_detail::GraspHold().apply(wrist, object, 0, refined, initial);
  if (out_of_reach == T) {
    std::ostringstream reach;
    reach << options.reach * 100.0f;
    log_warn("synthesize: the wrist is never within " + reach.str() +
             " cm of the object; the hand stays relaxed");
  } else if (out_of_reach > 0 && options.log_reach) {
    log_info("synthesize: " + std::to_string(out_of_reach) + " of " + std::to_string(T) +
             " frames out of reach use the relaxed hand");
  }

  // The task's own hand motion, if it has one (a dataset clip), is not the result: the output
  // carries the synthesized joints, and hand parameters only when fitted.
  Sequence out = task_of(task, /*keep_shape=*/true);
  out.joints = refined;
  out.joints_init = initial;
  synth_detail::fit_and_finish(scene, wrist, object, 0, options,
                               with_known_shape(options.fitting, scene.betas), out, times);
  times.total = since(t_start);
  if (timings) *timings = times;
  return out;
}

}  // namespace gears
