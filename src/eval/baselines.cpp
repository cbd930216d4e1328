/// @file
/// @brief The compared methods: model rows from one synthesis, relaxed hand, retrieval.
#include "gears/eval/baselines.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "gears/core/error.hpp"
#include "gears/core/progress.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/mirror.hpp"
#include "gears/data/sequence_synthesis.hpp"

namespace gears {

namespace {

RigidTransform wrist_pose(const Sequence& s, int t) {
  return RigidTransform::from_axis_angle(s.wrist_orient.row(t).transpose().cast<double>(),
                                         s.wrist_pos.row(t).transpose().cast<double>());
}

}  // namespace

Eigen::VectorXf known_shape(const HandModel& hand, const Sequence& task) {
  return task.hand_betas.size() == hand.num_betas() ? task.hand_betas : Eigen::VectorXf();
}

HandMotion relaxed_hand_motion(const HandModel& hand, const Sequence& task) {
  const int T = task.num_frames();
  const HandPose relaxed = relaxed_hand_pose(hand, known_shape(hand, task));
  MatrixXfR pose(T, 45);
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < 15; ++k) pose.block<1, 3>(t, 3 * k) = relaxed.theta.row(k + 1);
  // The orientation turns about the rest wrist joint, so this puts the wrist on wrist_pos.
  Points transl = task.wrist_pos;
  transl.rowwise() -= rest_skeleton(hand, relaxed.betas).row(0);
  return pose_hand_motion(hand, relaxed.betas, task.wrist_orient, pose, transl);
}

HandMotion fit_motion(const HandModel& hand, const MatrixXfR& joints, const Points& wrist_pos,
                      const Points& wrist_orient, const FitOptions& fitting) {
  const FitResult fit = fit_hand_on_wrist(hand, joints, wrist_pos, wrist_orient, fitting);
  return pose_hand_motion(hand, fit.betas, fit.orient, fit.pose, fit.transl);
}

MethodGroup model_methods(SynthesizeFn synth, const HandModel& hand, const std::string& name,
                          const std::string& description, const ModelMethodOptions& options) {
  MethodGroup g;
  g.methods.push_back({name, description});
  if (options.joint_init)
    g.methods.push_back({"JointInitNet alone",
                         "the same model's initial joints (displacement stage skipped), fitted"});
  g.predict = [synth, hand, options](const Sequence& task, const EvalObject& object) {
    const Sequence out = synth(task, object);
    GEARS_CHECK(out.has_hand_pose() && out.joints_init.rows() == task.num_frames(),
                "eval: synthesis returned no fitted hand or no initial joints");
    std::vector<HandMotion> motions{clip_motion(out, hand)};
    if (options.joint_init) {
      // joints_init already has synthesis's out-of-reach frames relaxed, so both rows differ
      // only in the displacement.
      FitOptions fitting = with_known_shape(options.fitting, known_shape(hand, task));
      if (fitting.w_penetration > 0)
        fitting = with_object(fitting, object.penetration_field(), task.object_trajectory().poses);
      motions.push_back(
          fit_motion(hand, out.joints_init, task.wrist_pos, task.wrist_orient, fitting));
    }
    return motions;
  };
  return g;
}

std::string model_switches(const ModelConfig& config) {
  const ModelConfig full;
  std::vector<std::string> parts;
  if (config.local.radius != full.local.radius) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "r = %g mm", config.local.radius * 1e3);
    parts.push_back(buf);
  }
  if (!config.displacement.enabled) parts.push_back("w/o displacement");
  if (config.displacement.mixer != full.displacement.mixer)
    parts.push_back(config.displacement.mixer == "fc" ? "w/o attention (FC mixer)"
                                                      : config.displacement.mixer + " mixer");
  if (!config.data.use_synthetic) parts.push_back("w/o synthetic");
  if (config.inference.refine_iterations > 1)
    parts.push_back("iterative (" + std::to_string(config.inference.refine_iterations) + ")");
  if (parts.empty()) return "full model";
  std::string s = parts[0];
  for (size_t i = 1; i < parts.size(); ++i) s += ", " + parts[i];
  return s;
}

MethodGroup relaxed_hand_method(const HandModel& hand) {
  MethodGroup g;
  g.methods.push_back({"relaxed hand", "mean hand pose on the given wrist, no network"});
  g.predict = [hand](const Sequence& task, const EvalObject&) {
    return std::vector<HandMotion>{relaxed_hand_motion(hand, task)};
  };
  return g;
}

Eigen::VectorXf cube_descriptor(const Points& samples, double area_per_sample,
                                const RigidTransform& object_pose, const RigidTransform& wrist_pose,
                                const CubeSensorConfig& box, int grid) {
  GEARS_CHECK(grid >= 1, "cube_descriptor: grid must be at least 1");
  Eigen::VectorXf d = Eigen::VectorXf::Zero(grid * grid * grid);
  // Eq. 1: P̃ = R_Hᵀ (R_O P + o − w).
  const RigidTransform to_wrist = wrist_pose.inverse() * object_pose;
  const Mat3 R = to_wrist.R.cast<float>();
  const Vec3 lo = to_wrist.t.cast<float>() -
                  Vec3(static_cast<float>(box.offset[0]), static_cast<float>(box.offset[1]),
                       static_cast<float>(box.offset[2])) +
                  Vec3::Constant(static_cast<float>(0.5 * box.side));
  const float scale = static_cast<float>(grid / box.side);
  const float cell_value = static_cast<float>(area_per_sample * 1e4);  // cm²
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    // Position relative to the box's minimum corner, in cells.
    const Vec3 c = (R * samples.row(i).transpose() + lo) * scale;
    if ((c.array() < 0.0f).any() || (c.array() > static_cast<float>(grid)).any()) continue;
    const int x = std::min(grid - 1, static_cast<int>(c.x()));
    const int y = std::min(grid - 1, static_cast<int>(c.y()));
    const int z = std::min(grid - 1, static_cast<int>(c.z()));
    d[(z * grid + y) * grid + x] += cell_value;
  }
  return d;
}

struct NearestNeighbourRetrieval::Impl {
  HandModel hand;
  RetrievalOptions options;
  MatrixXfR descriptors;  // N × grid³
  Eigen::VectorXf sq_norms;
  // Per database frame: the hand relative to its wrist.
  std::vector<int> sequence;  // into betas / rest_wrist
  MatrixXfR pose;             // N × 45
  std::vector<Mat3d> orient_in_wrist;
  std::vector<Vec3d> wrist_joint_in_wrist;
  std::vector<Eigen::VectorXf> betas;
  std::vector<Vec3d> rest_wrist;  // J0(β) per sequence

  Eigen::VectorXf describe(const Sequence& task, int t, const Points& samples,
                           double area_per_sample) const {
    return cube_descriptor(
        samples, area_per_sample,
        RigidTransform::from_axis_angle(task.obj_orient.row(t).transpose().cast<double>(),
                                        task.obj_transl.row(t).transpose().cast<double>()),
        wrist_pose(task, t), options.box, options.grid);
  }
};

NearestNeighbourRetrieval::NearestNeighbourRetrieval(const Dataset& dataset,
                                                     const std::string& split,
                                                     const HandModel& right_hand,
                                                     const RetrievalOptions& options)
    : m_impl(std::make_unique<Impl>()) {
  Impl& m = *m_impl;
  GEARS_CHECK(right_hand.side == "right", "retrieval: the hand model must be a right hand");
  GEARS_CHECK(options.frame_step >= 1, "retrieval: frame step must be at least 1");
  m.hand = right_hand;
  m.options = options;
  std::vector<int> ids = dataset.sequences(split);
  if (options.max_sequences >= 0 && static_cast<int>(ids.size()) > options.max_sequences)
    ids.resize(options.max_sequences);

  struct Samples {
    Points points;
    double area_per_sample = 0;
  };
  std::map<std::string, Samples> objects;
  std::vector<Eigen::VectorXf> rows;
  std::vector<Eigen::RowVectorXf> poses;
  std::unique_ptr<ProgressBar> bar;
  if (options.progress)
    bar = std::make_unique<ProgressBar>(static_cast<int64_t>(ids.size()), "retrieval database",
                                        "seq");
  for (int id : ids) {
    const Sequence raw = dataset.read(id);
    if (!raw.has_hand_pose()) {
      if (bar) bar->tick();
      continue;
    }
    const Sequence clip = right_handed(raw, right_hand);
    const std::string key = dataset.entry(id).object + "/" + raw.side;
    auto it = objects.find(key);
    if (it == objects.end()) {
      TriangleMesh mesh = TriangleMesh::of_sequence(dataset.path(id), raw);
      if (raw.side == "left") mesh = mirror_mesh(mesh);
      const ObjectSurface surface(mesh, options.surface_samples, options.seed);
      it =
          objects.emplace(key, Samples{surface.points(), mesh.total_area() / surface.size()}).first;
    }
    const int s = static_cast<int>(m.betas.size());
    m.betas.push_back(clip.hand_betas);
    m.rest_wrist.push_back(
        rest_skeleton(right_hand, clip.hand_betas).row(0).transpose().cast<double>());
    for (int t = 0; t < clip.num_frames(); t += options.frame_step) {
      rows.push_back(m.describe(clip, t, it->second.points, it->second.area_per_sample));
      const RigidTransform w = wrist_pose(clip, t);
      const Mat3d R = axis_angle_to_matrix(clip.hand_orient.row(t).transpose().cast<double>());
      // The posed wrist joint: the orientation turns about J0(β), then transl moves it.
      const Vec3d j0 = m.rest_wrist[s] + clip.hand_transl.row(t).transpose().cast<double>();
      m.sequence.push_back(s);
      m.orient_in_wrist.push_back(w.R.transpose() * R);
      m.wrist_joint_in_wrist.push_back(w.inverse().apply(j0));
      poses.push_back(clip.hand_pose.row(t));
    }
    if (bar) bar->tick();
  }
  if (bar) bar->finish();
  GEARS_CHECK(!rows.empty(), "retrieval: dataset ", dataset.dir(),
              " has no clip with hand poses in split '", split, "'");
  const int D = options.grid * options.grid * options.grid;
  m.descriptors.resize(static_cast<Eigen::Index>(rows.size()), D);
  m.pose.resize(static_cast<Eigen::Index>(rows.size()), 45);
  for (size_t i = 0; i < rows.size(); ++i) {
    m.descriptors.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
    m.pose.row(static_cast<Eigen::Index>(i)) = poses[i];
  }
  m.sq_norms = m.descriptors.rowwise().squaredNorm();
}

NearestNeighbourRetrieval::~NearestNeighbourRetrieval() = default;
NearestNeighbourRetrieval::NearestNeighbourRetrieval(NearestNeighbourRetrieval&&) noexcept =
    default;
NearestNeighbourRetrieval& NearestNeighbourRetrieval::operator=(
    NearestNeighbourRetrieval&&) noexcept = default;

int NearestNeighbourRetrieval::size() const {
  return static_cast<int>(m_impl->descriptors.rows());
}

int NearestNeighbourRetrieval::sequences() const {
  return static_cast<int>(m_impl->betas.size());
}

int NearestNeighbourRetrieval::frame_step() const {
  return m_impl->options.frame_step;
}

std::vector<int> NearestNeighbourRetrieval::nearest(const Sequence& task,
                                                    const EvalObject& object) const {
  const Impl& m = *m_impl;
  const int T = task.num_frames();
  const double area_per_sample = object.mesh().total_area() / object.surface().size();
  MatrixXfR q(T, m.descriptors.cols());
  for (int t = 0; t < T; ++t)
    q.row(t) = m.describe(task, t, object.surface().points(), area_per_sample).transpose();
  // ‖d − q‖² = ‖d‖² − 2 d·q + ‖q‖²; the last term does not change the argmin. Blocks of the
  // database keep the product's memory bounded.
  std::vector<int> best(T, 0);
  std::vector<float> best_d(T, std::numeric_limits<float>::infinity());
  const Eigen::Index N = m.descriptors.rows(), block = 8192;
  for (Eigen::Index b = 0; b < N; b += block) {
    const Eigen::Index n = std::min(block, N - b);
    const Eigen::MatrixXf dots = m.descriptors.middleRows(b, n) * q.transpose();  // n × T
    for (int t = 0; t < T; ++t)
      for (Eigen::Index i = 0; i < n; ++i) {
        const float d = m.sq_norms[b + i] - 2.0f * dots(i, t);
        if (d < best_d[t]) best_d[t] = d, best[t] = static_cast<int>(b + i);
      }
  }
  return best;
}

HandMotion NearestNeighbourRetrieval::predict(const Sequence& task,
                                              const EvalObject& object) const {
  const Impl& m = *m_impl;
  const std::vector<int> idx = nearest(task, object);
  const int T = task.num_frames();
  HandMotion out;
  out.joints.resize(T, 63);
  out.verts.resize(T, 3 * m.hand.num_verts());
  const Eigen::VectorXf shape = known_shape(m.hand, task);
  const Vec3d shape_wrist =
      shape.size() ? Vec3d(rest_skeleton(m.hand, shape).row(0).transpose().cast<double>())
                   : Vec3d::Zero();
  for (int t = 0; t < T; ++t) {
    const int i = idx[t];
    const int s = m.sequence[i];
    const RigidTransform w = wrist_pose(task, t);
    // The retrieved pose on the task's own hand when its shape is known.
    const Vec3d rest_wrist = shape.size() ? shape_wrist : m.rest_wrist[s];
    const HandPose p = make_hand_pose(
        shape.size() ? shape : m.betas[s],
        matrix_to_axis_angle(w.R * m.orient_in_wrist[i]).cast<float>(), m.pose.row(i).transpose(),
        (w.apply(m.wrist_joint_in_wrist[i]) - rest_wrist).cast<float>());
    out.set_frame(t, pose_hand(m.hand, p));
  }
  return out;
}

MethodGroup retrieval_method(const NearestNeighbourRetrieval& retrieval) {
  MethodGroup g;
  // The database's size belongs in the report: the baseline is only as good as what it holds.
  g.methods.push_back({"nearest neighbour",
                       "training hand of the nearest cube-sensor descriptor, on the given "
                       "wrist (database: " +
                           std::to_string(retrieval.size()) + " frames of " +
                           std::to_string(retrieval.sequences()) +
                           " training clips, one in every " +
                           std::to_string(retrieval.frame_step()) + " frames)"});
  const NearestNeighbourRetrieval* r = &retrieval;
  g.predict = [r](const Sequence& task, const EvalObject& object) {
    return std::vector<HandMotion>{r->predict(task, object)};
  };
  return g;
}

}  // namespace gears
