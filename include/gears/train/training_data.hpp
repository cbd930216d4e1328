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
#include "gears/nn/sensing.hpp"

namespace gears {

/// What training reads of one clip.
struct TrainingSequence {
  std::string name;    ///< where it came from (file), for messages
  std::string object;  ///< key into TrainingSet::surfaces
  Trajectory wrist;    ///< world wrist poses (right hand)
  Trajectory object_trajectory;
  MatrixXfR joints;  ///< #T by 63 ground-truth joints, world frame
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
  /// mesh is `mesh` under the key `object`.
  void add(const Sequence& seq, const std::string& name, const std::string& object,
           const TriangleMesh& mesh, const ModelConfig& config);
  /// Cuts every sequence into windows of `window` frames `stride` apart; a sequence shorter
  /// than a window gives one window (padded by repeating its last frame).
  void make_windows(int window, int stride);
};

/// Window starts for a sequence of T frames.
std::vector<int> window_starts(int T, int window, int stride);

/// Loads split `split` ("train", "val", "test") of a gears dataset folder.
TrainingSet load_training_set(const std::string& dataset_dir, const std::string& split,
                              const ModelConfig& config);

}  // namespace gears
