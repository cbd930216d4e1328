/// @file
/// @brief Training sequences in memory, cut into windows (DESIGN §5: 30 frames, stride 15).
/// Left-hand clips are mirrored to the right hand, since the model is a right-hand model
/// (DESIGN §3).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "gears/core/sequence.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/nn/sensing.hpp"

namespace gears {

/// What training reads of one clip.
struct TrainingSequence {
  std::string name;    ///< where it came from (file), for messages
  std::string object;  ///< key into TrainingSet::surfaces
  Trajectory wrist;    ///< world wrist poses (right hand)
  Trajectory object_trajectory;
  MatrixXfR joints;  ///< #T by 63 ground-truth joints, world frame
  /// The hand's rest skeleton (21 by 3) when the clip gives its shape (hand_betas), else empty.
  Points rest;
  /// With `rest`: the ground truth moved onto the mean hand (retarget_joints), the target of the
  /// JointInitNet, which predicts mean-hand joints; else empty (the JointInitNet learns `joints`).
  MatrixXfR mean_hand_joints;
  int num_frames() const { return wrist.size(); }
};

/// A window: sequence index and first frame.
using WindowRef = std::pair<int, int>;

/// Training or validation data with the object surfaces its sequences use.
struct TrainingSet {
  std::vector<TrainingSequence> sequences;
  std::map<std::string, ObjectSurfaces> surfaces;
  std::vector<WindowRef> windows;

  /// Adds a clip (validated; a left hand is mirrored in x, the mesh with it) whose object
  /// mesh is `mesh` under the key `object`. With `hand` (the right hand the data was made
  /// with) a clip's hand_betas become its known shape (TrainingSequence::rest).
  void add(const Sequence& seq, const std::string& name, const std::string& object,
           const TriangleMesh& mesh, const ModelConfig& config, const HandModel* hand = nullptr);
  /// Cuts every sequence into windows of `window` frames `stride` apart; a sequence shorter
  /// than a window gives one window (padded by repeating its last frame).
  void make_windows(int window, int stride);
  /// Drops the sequences (and surfaces) of the objects in cross-fitting fold `fold` of
  /// `folds`: the training data of a JointInitNet that must not see them. Call before
  /// make_windows.
  void hold_out_fold(int fold, int folds);
};

/// The cross-fitting fold (0 … folds − 1) of an object, fixed by its name: a hash, so it is
/// the same in every run and on every machine. A left hand's mirrored copy ("NAME#mirrored")
/// is in its object's fold.
int object_fold(const std::string& object, int folds);

/// Window starts for a sequence of T frames.
std::vector<int> window_starts(int T, int window, int stride);

/// Loads split `split` ("train", "val", "test") of a gears dataset folder; `hand` as in
/// TrainingSet::add.
TrainingSet load_training_set(const std::string& dataset_dir, const std::string& split,
                              const ModelConfig& config, const HandModel* hand = nullptr);

}  // namespace gears
