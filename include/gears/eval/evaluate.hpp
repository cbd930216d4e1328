/// @file
/// @brief Evaluation of predicted hand motions against ground truth (paper §4.2, DESIGN §6):
/// per-sequence metrics, their frame-weighted aggregation, and the run over a dataset split
/// with several methods side by side.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gears/core/sequence.hpp"
#include "gears/core/trajectory.hpp"
#include "gears/data/dataset.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/sdf_grid.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/sensors/object_surface.hpp"

namespace gears {

/// Settings of the mesh metrics.
struct EvalOptions {
  double voxel_pitch = 0.005;        ///< m, voxel side of the intersection volume (paper: 5 mm)
  float contact_threshold = 0.002f;  ///< m, contact distance of C-IoU and contact ratio
  /// Mesh metrics (PD, IV, C-IoU, contact ratio) on frames 0, k, 2k, … only; MPJPE and jitter
  /// always use every frame.
  int frame_step = 1;
  int contact_samples = 4000;  ///< object surface samples the contact maps live on
  uint64_t seed = 0;           ///< of those samples

  /// Throws gears::Error naming the option when a value is out of range.
  void validate() const;
};

/// One object made ready for measuring: template mesh, its inside/distance query and the
/// surface samples of the contact maps. Not copyable (the query owns an Embree scene).
class EvalObject {
 public:
  /// `name`: the dataset's name of the object (DatasetEntry::object), for methods that differ
  /// by object (e.g. one adapted model per object).
  EvalObject(TriangleMesh mesh, const EvalOptions& options, std::string name = "");
  const std::string& name() const { return m_name; }
  const TriangleMesh& mesh() const { return m_mesh; }
  const MeshQuery& query() const { return *m_query; }
  const ObjectSurface& surface() const { return *m_surface; }
  /// The mesh's penetration_field (hand fitting's penetration term), built on first use.
  std::shared_ptr<const SdfGrid> penetration_field() const;

 private:
  std::string m_name;
  TriangleMesh m_mesh;
  mutable std::shared_ptr<const SdfGrid> m_penetration;
  mutable std::once_flag m_penetration_once;
  std::unique_ptr<MeshQuery> m_query;
  std::unique_ptr<ObjectSurface> m_surface;
};

/// MPJPE by time from the clip's grasp frame (not in the paper): bin k holds the frames t whose
/// offset t − grasp_frame lies in [phase_bin_start(k), phase_bin_start(k) + kPhaseBinFrames),
/// except that the first bin also holds every earlier frame and the last every later one:
/// before −30, −30…−20, …, 20…30, from 30 on. The reach is the bins before 0.
inline constexpr int kPhaseBinFrames = 10, kPhaseBinsBefore = 4, kPhaseBins = 8;
inline int phase_bin_start(int k) {
  return kPhaseBinFrames * (k - kPhaseBinsBefore);
}
/// The bin of a frame `offset` frames after the grasp frame (negative: before it).
int phase_bin_of(int offset);

/// The metrics of one method on one sequence, in the report's units.
struct SequenceMetrics {
  std::string method;
  std::string sequence;  ///< sequence file, relative to the dataset
  std::string object;
  int frames = 0;          ///< frames of MPJPE
  int jitter_frames = 0;   ///< frames with an acceleration (frames − 2, at least 0)
  int mesh_frames = 0;     ///< frames measured for PD, IV and contact ratio (frame_step)
  int contact_frames = 0;  ///< of them, those with ground-truth contact (C-IoU's frames)
  double mpjpe = 0;        ///< mm, 21 joints, world frame
  /// Frames from the clip's grasp frame on (the hold and carry; DatasetEntry::grasp_frame), where
  /// the reach's random start (paper §3.5) no longer shows; 0 when the clip has none.
  int held_frames = 0;
  double mpjpe_held = std::numeric_limits<double>::quiet_NaN();  ///< mm over the held frames
  /// Frames and MPJPE (mm; NaN without frames) of each phase bin (kPhaseBins); both empty when
  /// the clip has no grasp frame or the row was written before they existed.
  std::vector<int> phase_frames;
  std::vector<double> phase_mpjpe;
  std::vector<double> joint_error;  ///< mm per joint (DESIGN §3 order), mean over frames
  double penetration_depth = 0;     ///< mm, per-frame maximum depth, mean over mesh frames
  double intersection_volume = 0;   ///< cm³, mean over mesh frames
  double contact_iou = std::numeric_limits<double>::quiet_NaN();  ///< %, NaN: no GT contact
  double jitter = 0;                                              ///< mm/frame²
  double contact_ratio = 0;  ///< %, mesh frames in which the hand touches the object
};

/// Measures `pred` against `truth` (both T frames of the same hand model, `hand_faces`) on
/// `object` posed by `object_motion` (T poses): MPJPE and jitter over all frames; per measured
/// frame, the hand vertices move into the object's template frame and give the penetration
/// depth (largest depth of a vertex inside), the intersection volume (voxels inside both
/// closed meshes), the contact maps (object samples within contact_threshold of a hand vertex)
/// of prediction and truth, and whether the hand touches (a vertex within the threshold or
/// inside). `grasp_frame` ≥ 0: MPJPE also over the frames from it on (mpjpe_held) and by
/// phase bin (phase_frames, phase_mpjpe). method/
/// sequence/object are left empty. Throws gears::Error on mismatched shapes.
SequenceMetrics measure_sequence(const HandMotion& pred, const HandMotion& truth,
                                 const Faces& hand_faces, const EvalObject& object,
                                 const Trajectory& object_motion, const EvalOptions& options = {},
                                 int grasp_frame = -1);

/// Frame-weighted means of a set of rows (one method; one object or all): every metric is the
/// mean over all frames the rows counted for it, pooled — i.e. the mean over sequences
/// weighted by frames (MPJPE), held_frames (MPJPE held), jitter_frames (jitter), mesh_frames
/// (PD, IV, contact ratio) and contact_frames (C-IoU). A metric without frames is NaN.
struct MetricSummary {
  std::string method;
  std::string object;  ///< empty: every object
  int sequences = 0;
  int frames = 0, held_frames = 0, jitter_frames = 0, mesh_frames = 0, contact_frames = 0;
  double mpjpe = 0, mpjpe_held = 0, penetration_depth = 0, intersection_volume = 0, contact_iou = 0,
         jitter = 0, contact_ratio = 0;
  /// mm per joint, weighted by frames like MPJPE; empty when a row has none (an old report).
  std::vector<double> joint_error;
  /// The phase bins pooled over the rows that have them (weighted by their frames); empty when
  /// none has.
  std::vector<int> phase_frames;
  std::vector<double> phase_mpjpe;
};

/// The summary of `rows` (any mix of sequences; method and object are taken from the
/// arguments, not checked).
MetricSummary summarize(const std::vector<SequenceMetrics>& rows, const std::string& method,
                        const std::string& object = "");

/// A method row of the report.
struct MethodInfo {
  std::string name;         ///< e.g. "gears", "relaxed hand"
  std::string description;  ///< one line: what it does
};

/// Predicts one motion per method of a group for a task: the inputs of a ground-truth clip
/// (right hand, world frame; hand keys cleared) and its object. One call may serve several
/// methods (the full model and JointInitNet alone share one synthesis).
using GroupPredictor =
    std::function<std::vector<HandMotion>(const Sequence& task, const EvalObject& object)>;

/// Methods predicted together.
struct MethodGroup {
  std::vector<MethodInfo> methods;
  GroupPredictor predict;  ///< returns methods.size() motions
};

/// Settings of a dataset evaluation.
struct DatasetEvalOptions {
  EvalOptions metrics;
  std::string split = "test";
  int max_sequences = -1;     ///< the first N of the split (< 0: all)
  bool include_truth = true;  ///< also measure the ground truth itself (PD/IV of the data)
  /// The tasks keep the clip's hand_betas: the hand is known (the paper's input is the wrist of
  /// "the target MANO hand"), its shape given to every method. False: the shape is unknown,
  /// every method predicts the mean hand and fits the shape.
  bool known_shape = true;
  bool progress = true;  ///< progress bar on stderr
  /// A file where each finished clip's rows are kept as the run goes (eval/journal.hpp): run
  /// again after a kill, the evaluation takes the clips done from it and measures the rest.
  /// Empty: none.
  std::string journal;
  /// What else tells this run from another for the journal (the CLI: its command line and the
  /// checkpoints' sizes and times); the dataset, split, methods and options count already.
  std::string journal_key;
};

/// The result of a dataset evaluation: every (method, sequence) row and the summaries.
struct EvalReport {
  std::string dataset;  ///< folder
  std::string split;
  EvalOptions options;
  bool known_shape = true;                ///< DatasetEvalOptions::known_shape of the run
  std::vector<MethodInfo> methods;        ///< in row order
  std::vector<SequenceMetrics> rows;      ///< per method and sequence
  std::vector<MetricSummary> overall;     ///< one per method, methods' order
  std::vector<MetricSummary> per_object;  ///< per method, then object name
  /// Fills overall and per_object from rows.
  void summarize_rows();
};

/// A ground-truth clip in the right-hand frame: a left clip is mirrored (mirror_sequence with
/// `right.mirrored()` as its model); a right one is returned as is.
Sequence right_handed(const Sequence& clip, const HandModel& right);

/// The motion of a clip's hand: its joints, and its verts or, when absent, the hand model
/// posed from its parameters (hand_betas, hand_orient, hand_pose, hand_transl).
HandMotion clip_motion(const Sequence& clip, const HandModel& hand);

/// Evaluates every group on the first max_sequences clips of the split: each clip is made
/// right-handed (metrics do not change under mirroring), its object loaded once per object,
/// every method predicts from the clip's inputs and is measured against the clip's hand.
/// The ground truth row (when include_truth) is called "ground truth". Throws gears::Error
/// naming the dataset and split when the split is empty.
EvalReport evaluate_dataset(const Dataset& dataset, const HandModel& right_hand,
                            const std::vector<MethodGroup>& groups,
                            const DatasetEvalOptions& options = {});

}  // namespace gears
