/// @file
/// @brief Training sequences and windows.
#include "gears/train/training_data.hpp"

#include <algorithm>

#include "gears/core/error.hpp"
#include "gears/core/progress.hpp"
#include "gears/data/dataset.hpp"
#include "gears/data/mirror.hpp"
#include "gears/hand/ik.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/sequence_io.hpp"

namespace gears {

namespace {
/// The key suffix of a left-hand clip's mirrored object (TrainingSet::add).
constexpr const char* kMirroredSuffix = "#mirrored";

/// FNV-1a: a seed from a name that is the same on every platform (std::hash is not); also
/// the hash of object_fold.
uint64_t name_seed(const std::string& s) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}
}  // namespace

std::vector<int> window_starts(int T, int window, int stride) {
  GEARS_CHECK(window > 0 && stride > 0, "window (", window, ") and stride (", stride,
              ") must be positive");
  std::vector<int> starts;
  if (T <= window) return {0};
  for (int s = 0; s + window <= T; s += stride) starts.push_back(s);
  // The tail: one last window ending at the final frame, so no frame is left out.
  if (starts.back() + window < T) starts.push_back(T - window);
  return starts;
}

void TrainingSet::add(const Sequence& seq_in, const std::string& name, const std::string& object,
                      const TriangleMesh& mesh_in, const ModelConfig& config,
                      const HandModel* hand) {
  seq_in.validate(name);
  GEARS_CHECK(seq_in.has_joints(), name,
              ": key 'joints' is missing; training needs ground-truth joints");
  const bool left = seq_in.side == "left";
  TrainingSequence s;
  s.name = name;
  s.object = left ? object + kMirroredSuffix : object;
  const Points wrist_pos = left ? mirror_points(seq_in.wrist_pos) : seq_in.wrist_pos;
  const Points wrist_rot = left ? mirror_axis_angles(seq_in.wrist_orient) : seq_in.wrist_orient;
  const Points obj_pos = left ? mirror_points(seq_in.obj_transl) : seq_in.obj_transl;
  const Points obj_rot = left ? mirror_axis_angles(seq_in.obj_orient) : seq_in.obj_orient;
  s.wrist = Trajectory::from_arrays(wrist_pos, wrist_rot, seq_in.fps);
  s.object_trajectory = Trajectory::from_arrays(obj_pos, obj_rot, seq_in.fps);
  s.joints = seq_in.joints;
  if (left) {
    for (int k = 0; k < s.joints.cols(); k += 3) s.joints.col(k) *= -1.0f;
  }
  if (hand && seq_in.hand_betas.size() == hand->num_betas()) {
    s.rest = rest_skeleton(*hand, seq_in.hand_betas);
    const Points mean_rest = rest_skeleton(*hand, Eigen::VectorXf::Zero(hand->num_betas()));
    s.mean_hand_joints.resize(s.joints.rows(), 63);
    for (Eigen::Index t = 0; t < s.joints.rows(); ++t) {
      const Points j = Eigen::Map<const Points>(s.joints.row(t).data(), 21, 3);
      const Points m = retarget_joints(j, s.rest, mean_rest, static_cast<int>(t));
      s.mean_hand_joints.row(t) = Eigen::Map<const Eigen::RowVectorXf>(m.data(), 63);
    }
  }
  if (!surfaces.count(s.object)) {
    const uint64_t seed = name_seed(s.object);
    surfaces[s.object] = make_object_surfaces(left ? mirror_mesh(mesh_in) : mesh_in, config, seed);
  }
  sequences.push_back(std::move(s));
}

int object_fold(const std::string& object, int folds) {
  GEARS_CHECK(folds >= 1, "object_fold: need at least one fold, got ", folds);
  const std::string name = object.substr(0, object.rfind(kMirroredSuffix));
  return static_cast<int>(name_seed(name) % static_cast<uint64_t>(folds));
}

void TrainingSet::hold_out_fold(int fold, int folds) {
  GEARS_CHECK(folds >= 2 && fold >= 0 && fold < folds, "hold-out fold ", fold, "/", folds,
              ": need 0 <= fold < folds and folds >= 2");
  std::vector<TrainingSequence> kept;
  std::map<std::string, ObjectSurfaces> used;
  for (TrainingSequence& s : sequences) {
    if (object_fold(s.object, folds) == fold) continue;
    if (!used.count(s.object)) used.emplace(s.object, std::move(surfaces.at(s.object)));
    kept.push_back(std::move(s));
  }
  sequences = std::move(kept);
  surfaces = std::move(used);
  windows.clear();
}

void TrainingSet::make_windows(int window, int stride) {
  windows.clear();
  for (int i = 0; i < static_cast<int>(sequences.size()); ++i)
    for (int start : window_starts(sequences[i].num_frames(), window, stride))
      windows.emplace_back(i, start);
}

}  // namespace gears

namespace gears {

TrainingSet load_training_set(const std::string& dataset_dir, const std::string& split,
                              const ModelConfig& config, const HandModel* hand) {
  const Dataset dataset = Dataset::open(dataset_dir);
  TrainingSet set;
  std::map<std::string, TriangleMesh> meshes;  // by mesh path: each is read once
  const std::vector<int> ids = dataset.sequences(split);
  ProgressBar bar(static_cast<int64_t>(ids.size()), "loading " + split, "seq");
  for (int i : ids) {
    const DatasetEntry& e = dataset.entry(i);
    // The "w/o synthetic" ablation keeps only captured (imported) clips, not those made from
    // static grasps (paper §3.5).
    if (!config.data.use_synthetic && e.grasp >= 0) continue;
    const std::string path = dataset.path(i);
    const Sequence seq = dataset.read(i);
    const std::string mesh = resolve_obj_mesh(path, seq);
    if (!meshes.count(mesh)) meshes.emplace(mesh, TriangleMesh::of_sequence(path, seq));
    set.add(seq, path, mesh, meshes.at(mesh), config, hand);
    bar.tick();
  }
  return set;
}

}  // namespace gears
