/// @file
/// @brief Per-sequence metrics, frame-weighted summaries and the dataset evaluation loop.
#include "gears/eval/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "gears/core/error.hpp"
#include "gears/core/joint_metrics.hpp"
#include "gears/core/log.hpp"
#include "gears/core/progress.hpp"
#include "gears/data/grasp_quality.hpp"
#include "gears/data/mirror.hpp"
#include "gears/eval/journal.hpp"
#include "gears/eval/metrics.hpp"
#include "gears/eval/report.hpp"
#include "gears/geometry/voxelize.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/hand/fit_hand.hpp"
#include "gears/hand/pose_hand.hpp"

namespace fs = std::filesystem;

namespace gears {

void EvalOptions::validate() const {
  GEARS_CHECK(voxel_pitch > 0 && voxel_pitch < 0.1, "eval: voxel pitch ", voxel_pitch,
              " m is out of range (0, 0.1)");
  GEARS_CHECK(contact_threshold > 0, "eval: contact threshold must be positive");
  GEARS_CHECK(frame_step >= 1, "eval: frame step must be at least 1, got ", frame_step);
  GEARS_CHECK(contact_samples >= 1, "eval: contact samples must be at least 1");
}

EvalObject::EvalObject(TriangleMesh mesh, const EvalOptions& options, std::string name)
    : m_name(std::move(name)),
      m_mesh(std::move(mesh)),
      m_query(std::make_unique<MeshQuery>(m_mesh)),
      m_surface(std::make_unique<ObjectSurface>(m_mesh, options.contact_samples, options.seed)) {}

std::shared_ptr<const SdfGrid> EvalObject::penetration_field() const {
  std::call_once(m_penetration_once, [this] { m_penetration = gears::penetration_field(m_mesh); });
  return m_penetration;
}

namespace {

/// Frame t of a #T by 3N block matrix as #N by 3 points.
Points frame_points(const MatrixXfR& m, int t) {
  return Eigen::Map<const Points>(m.row(t).data(), m.cols() / 3, 3);
}

void check_motion(const HandMotion& m, int T, int V, const char* what) {
  GEARS_CHECK(m.joints.rows() == T && m.joints.cols() == 63, "eval: ", what, " joints are ",
              m.joints.rows(), " by ", m.joints.cols(), ", expected ", T, " by 63");
  GEARS_CHECK(m.verts.rows() == T && m.verts.cols() == 3 * V, "eval: ", what, " vertices are ",
              m.verts.rows(), " by ", m.verts.cols(), ", expected ", T, " by ", 3 * V);
  GEARS_CHECK(m.joints.allFinite() && m.verts.allFinite(), "eval: ", what,
              " has a NaN or infinite value");
}

/// Frames and MPJPE (mm) of each phase bin of a clip whose grasp frame is `grasp_frame`.
void measure_phases(const MatrixXfR& pred, const MatrixXfR& truth, int grasp_frame,
                    SequenceMetrics& m) {
  const int T = static_cast<int>(truth.rows());
  m.phase_frames.assign(kPhaseBins, 0);
  m.phase_mpjpe.assign(kPhaseBins, std::numeric_limits<double>::quiet_NaN());
  for (int t = 0; t < T;) {  // the bins' frames are consecutive
    const int k = phase_bin_of(t - grasp_frame);
    int end = t;
    while (end < T && phase_bin_of(end - grasp_frame) == k) ++end;
    m.phase_frames[k] = end - t;
    m.phase_mpjpe[k] = 1e3 * mpjpe(pred.middleRows(t, end - t), truth.middleRows(t, end - t));
    t = end;
  }
}

}  // namespace

int phase_bin_of(int offset) {
  const int k = offset >= 0 ? offset / kPhaseBinFrames + kPhaseBinsBefore
                            : kPhaseBinsBefore - (-offset + kPhaseBinFrames - 1) / kPhaseBinFrames;
  return std::clamp(k, 0, kPhaseBins - 1);
}

SequenceMetrics measure_sequence(const HandMotion& pred, const HandMotion& truth,
                                 const Faces& hand_faces, const EvalObject& object,
                                 const Trajectory& object_motion, const EvalOptions& options,
                                 int grasp_frame) {
  options.validate();
  const int T = static_cast<int>(truth.joints.rows());
  GEARS_CHECK(T > 0, "eval: empty ground truth");
  const int V = static_cast<int>(truth.verts.cols() / 3);
  check_motion(truth, T, V, "ground truth");
  check_motion(pred, T, V, "prediction");
  GEARS_CHECK(object_motion.size() == T, "eval: ", object_motion.size(), " object poses for ", T,
              " frames");

  SequenceMetrics m;
  m.frames = T;
  m.jitter_frames = std::max(0, T - 2);
  m.joint_error = per_joint_error(pred.joints, truth.joints);
  for (double& e : m.joint_error) e *= 1e3;
  m.mpjpe = mpjpe_of(m.joint_error);
  if (grasp_frame >= 0 && grasp_frame < T) {
    m.held_frames = T - grasp_frame;
    m.mpjpe_held =
        1e3 * mpjpe(pred.joints.bottomRows(m.held_frames), truth.joints.bottomRows(m.held_frames));
    measure_phases(pred.joints, truth.joints, grasp_frame, m);
  }
  m.jitter = 1e3 * jitter(pred.joints);

  const Eigen::AlignedBox3f object_box = object.mesh().bounding_box();
  ContactIoU iou;
  double pd_sum = 0, iv_sum = 0;
  int touching = 0;
  for (int t = 0; t < T; t += options.frame_step) {
    // Into the object's template frame, where its query and samples live.
    const RigidTransform to_object = object_motion.poses[t].inverse();
    const Points p = to_object.apply(frame_points(pred.verts, t));
    const Points g = to_object.apply(frame_points(truth.verts, t));

    const Eigen::VectorXf d =
        hand_signed_distances(object.query(), p, 2 * options.contact_threshold);
    const float min_d = d.size() ? d.minCoeff() : 1.0f;
    pd_sum += std::max(0.0f, -min_d);
    touching += min_d <= options.contact_threshold;

    Eigen::AlignedBox3f hand_box;
    hand_box.setEmpty();
    for (Eigen::Index i = 0; i < p.rows(); ++i) hand_box.extend(p.row(i).transpose());
    if (hand_box.intersects(object_box)) {
      const MeshQuery hand(TriangleMesh(p, hand_faces));
      iv_sum += intersection_volume(hand, object.query(), options.voxel_pitch);
    }
    iou.add_frame(contact_map(object.surface(), p, options.contact_threshold),
                  contact_map(object.surface(), g, options.contact_threshold));
    ++m.mesh_frames;
  }
  m.penetration_depth = 1e3 * pd_sum / m.mesh_frames;
  m.intersection_volume = 1e6 * iv_sum / m.mesh_frames;
  m.contact_frames = iou.frames_with_contact();
  m.contact_iou = 100.0 * iou.mean();
  m.contact_ratio = 100.0 * touching / m.mesh_frames;
  return m;
}

namespace {

/// The rows' per-joint errors weighted by frames; empty if a row has none or they disagree.
std::vector<double> pooled_joint_error(const std::vector<SequenceMetrics>& rows, int frames) {
  if (rows.empty() || frames <= 0 || rows.front().joint_error.empty()) return {};
  std::vector<double> pooled(rows.front().joint_error.size(), 0.0);
  for (const SequenceMetrics& r : rows) {
    if (r.joint_error.size() != pooled.size()) return {};
    for (size_t k = 0; k < pooled.size(); ++k) pooled[k] += r.joint_error[k] * r.frames;
  }
  for (double& e : pooled) e /= frames;
  return pooled;
}

/// The rows' phase bins pooled, each weighted by its frames, over the rows that have them.
void pool_phases(const std::vector<SequenceMetrics>& rows, MetricSummary& s) {
  std::vector<double> sum(kPhaseBins, 0.0);
  for (const SequenceMetrics& r : rows) {
    if (r.phase_frames.size() != static_cast<size_t>(kPhaseBins)) continue;
    if (s.phase_frames.empty()) s.phase_frames.assign(kPhaseBins, 0);
    for (int k = 0; k < kPhaseBins; ++k)
      if (r.phase_frames[k] > 0) {
        s.phase_frames[k] += r.phase_frames[k];
        sum[k] += r.phase_mpjpe[k] * r.phase_frames[k];
      }
  }
  if (s.phase_frames.empty()) return;
  for (int k = 0; k < kPhaseBins; ++k)
    s.phase_mpjpe.push_back(s.phase_frames[k] ? sum[k] / s.phase_frames[k]
                                              : std::numeric_limits<double>::quiet_NaN());
}

}  // namespace

MetricSummary summarize(const std::vector<SequenceMetrics>& rows, const std::string& method,
                        const std::string& object) {
  MetricSummary s;
  s.method = method;
  s.object = object;
  double mp = 0, held = 0, jit = 0, pd = 0, iv = 0, ci = 0, cr = 0;
  for (const SequenceMetrics& r : rows) {
    ++s.sequences;
    s.frames += r.frames;
    s.jitter_frames += r.jitter_frames;
    s.mesh_frames += r.mesh_frames;
    s.contact_frames += r.contact_frames;
    mp += r.mpjpe * r.frames;
    s.held_frames += r.held_frames;
    held += r.held_frames ? r.mpjpe_held * r.held_frames : 0.0;
    jit += r.jitter_frames ? r.jitter * r.jitter_frames : 0.0;
    pd += r.penetration_depth * r.mesh_frames;
    iv += r.intersection_volume * r.mesh_frames;
    cr += r.contact_ratio * r.mesh_frames;
    ci += r.contact_frames ? r.contact_iou * r.contact_frames : 0.0;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto mean = [nan](double sum, int n) { return n > 0 ? sum / n : nan; };
  s.mpjpe = mean(mp, s.frames);
  s.mpjpe_held = mean(held, s.held_frames);
  s.joint_error = pooled_joint_error(rows, s.frames);
  pool_phases(rows, s);
  s.jitter = mean(jit, s.jitter_frames);
  s.penetration_depth = mean(pd, s.mesh_frames);
  s.intersection_volume = mean(iv, s.mesh_frames);
  s.contact_ratio = mean(cr, s.mesh_frames);
  s.contact_iou = mean(ci, s.contact_frames);
  return s;
}

void EvalReport::summarize_rows() {
  overall.clear();
  per_object.clear();
  for (const MethodInfo& method : methods) {
    std::vector<SequenceMetrics> mine;
    std::map<std::string, std::vector<SequenceMetrics>> by_object;
    for (const SequenceMetrics& r : rows)
      if (r.method == method.name) mine.push_back(r), by_object[r.object].push_back(r);
    overall.push_back(summarize(mine, method.name));
    for (const auto& [name, object_rows] : by_object)
      per_object.push_back(summarize(object_rows, method.name, name));
  }
}

Sequence right_handed(const Sequence& clip, const HandModel& right) {
  if (clip.side == "right") return clip;
  return mirror_sequence(clip, right.mirrored(), right, clip.obj_mesh);
}

HandMotion clip_motion(const Sequence& clip, const HandModel& hand) {
  const int T = clip.num_frames();
  HandMotion m;
  const bool has_params =
      clip.has_hand_pose() && clip.hand_orient.rows() == T && clip.hand_transl.rows() == T;
  GEARS_CHECK(clip.verts.rows() == T || has_params,
              "eval: the clip has neither vertices nor hand parameters");
  if (clip.verts.rows() == T) {
    m.verts = clip.verts;
  } else {
    m.verts.resize(T, 3 * hand.num_verts());
    m.joints.resize(T, 63);
    for (int t = 0; t < T; ++t) {
      const HandPose p =
          make_hand_pose(clip.hand_betas, clip.hand_orient.row(t).transpose(),
                         clip.hand_pose.row(t).transpose(), clip.hand_transl.row(t).transpose());
      const PosedHand posed = pose_hand(hand, p);
      m.verts.row(t) = Eigen::Map<const Eigen::RowVectorXf>(posed.verts.data(), posed.verts.size());
      m.joints.row(t) = Eigen::Map<const Eigen::RowVectorXf>(posed.joints.data(), 63);
    }
  }
  // The clip's own joints are the reference when it has them (e.g. imported captures).
  if (clip.has_joints()) m.joints = clip.joints;
  GEARS_CHECK(m.joints.rows() == T, "eval: the clip has no joints");
  return m;
}

EvalReport evaluate_dataset(const Dataset& dataset, const HandModel& right_hand,
                            const std::vector<MethodGroup>& groups,
                            const DatasetEvalOptions& options) {
  options.metrics.validate();
  GEARS_CHECK(right_hand.side == "right", "eval: the hand model must be a right hand");
  std::vector<int> ids = dataset.sequences(options.split);
  GEARS_CHECK(!ids.empty(), "eval: dataset ", dataset.dir(), " has no sequences in split '",
              options.split, "'");
  if (options.max_sequences >= 0 && static_cast<int>(ids.size()) > options.max_sequences)
    ids.resize(options.max_sequences);

  EvalReport report;
  report.dataset = dataset.dir();
  report.split = options.split;
  report.known_shape = options.known_shape;
  report.options = options.metrics;
  if (options.include_truth)
    report.methods.push_back({"ground truth", "the data's own hands (PD/IV/contact of the data)"});
  for (const MethodGroup& g : groups)
    for (const MethodInfo& m : g.methods) report.methods.push_back(m);
  std::unique_ptr<EvalJournal> journal;
  if (!options.journal.empty()) {
    // The run's identity: the report's header (dataset, split, options, methods), the clips
    // taken and the caller's key.
    journal = std::make_unique<EvalJournal>(options.journal, report_json(report) + " first " +
                                                                 std::to_string(ids.size()) +
                                                                 " clips; " + options.journal_key);
    if (journal->size() > 0)
      log_info("eval: continuing a killed run: " + std::to_string(journal->size()) + " of " +
               std::to_string(ids.size()) + " clips done (" + options.journal + ")");
  }

  // Objects are shared by many clips: load each once (per side, as left clips are mirrored).
  std::map<std::string, std::unique_ptr<EvalObject>> objects;
  std::unique_ptr<ProgressBar> bar;
  if (options.progress)
    bar = std::make_unique<ProgressBar>(static_cast<int64_t>(ids.size()), "eval", "seq");
  for (int id : ids) {
    const DatasetEntry& entry = dataset.entry(id);
    if (const std::vector<SequenceMetrics>* done = journal ? journal->done(entry.file) : nullptr) {
      report.rows.insert(report.rows.end(), done->begin(), done->end());
      if (bar) bar->tick();
      continue;
    }
    const Sequence raw = dataset.read(id);
    raw.validate(dataset.path(id));
    const Sequence clip = right_handed(raw, right_hand);
    const std::string key = entry.object + "/" + raw.side;
    auto it = objects.find(key);
    if (it == objects.end()) {
      TriangleMesh mesh = TriangleMesh::of_sequence(dataset.path(id), raw);
      if (raw.side == "left") mesh = mirror_mesh(mesh);
      it = objects
               .emplace(key, std::make_unique<EvalObject>(std::move(mesh), options.metrics,
                                                          entry.object))
               .first;
    }
    const EvalObject& object = *it->second;
    const HandMotion truth = clip_motion(clip, right_hand);
    const Trajectory object_motion = clip.object_trajectory();
    const Sequence task = task_of(clip, options.known_shape);

    std::vector<SequenceMetrics> rows;
    auto add_row = [&](const std::string& method, const HandMotion& pred) {
      SequenceMetrics r = measure_sequence(pred, truth, right_hand.faces, object, object_motion,
                                           options.metrics, entry.grasp_frame);
      r.method = method;
      r.sequence = entry.file;
      r.object = entry.object;
      rows.push_back(r);
    };
    if (options.include_truth) add_row("ground truth", truth);
    for (const MethodGroup& g : groups) {
      const std::vector<HandMotion> preds = g.predict(task, object);
      GEARS_CHECK(preds.size() == g.methods.size(), "eval: a method group returned ", preds.size(),
                  " motions for ", g.methods.size(), " methods");
      for (size_t i = 0; i < preds.size(); ++i) {
        try {
          add_row(g.methods[i].name, preds[i]);
        } catch (const Error& e) {
          GEARS_FAIL("eval: ", g.methods[i].name, " on ", dataset.path(id), ": ", e.what());
        }
      }
    }
    report.rows.insert(report.rows.end(), rows.begin(), rows.end());
    if (journal) journal->add(entry.file, rows);
    if (bar) bar->tick();
  }
  if (bar) bar->finish();
  report.summarize_rows();
  return report;
}

}  // namespace gears
