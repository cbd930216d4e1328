/// @file
/// @brief The methods `gears eval` compares (issue 6): the full model and JointInitNet alone
/// (from one synthesis), the relaxed hand on the given wrist, and nearest-neighbour retrieval
/// of a training hand by a cube-sensor descriptor.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gears/eval/evaluate.hpp"
#include "gears/hand/fit_hand.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/nn/config.hpp"
#include "gears/sensors/sensor_config.hpp"

namespace gears {

/// The task's known hand shape: its hand_betas when they fit `hand`, else empty (unknown).
Eigen::VectorXf known_shape(const HandModel& hand, const Sequence& task);

/// The relaxed hand on the task's wrist: the known shape (else zero), mean_hand_pose, global
/// orientation = wrist_orient and the wrist joint on wrist_pos. No network, no object.
HandMotion relaxed_hand_motion(const HandModel& hand, const Sequence& task);

/// A joints-only prediction made a mesh: fit_hand_on_wrist of the #T by 63 joints on the
/// task's wrist (`wrist_pos`, `wrist_orient`), as synthesize does.
HandMotion fit_motion(const HandModel& hand, const MatrixXfR& joints, const Points& wrist_pos,
                      const Points& wrist_orient, const FitOptions& fitting = {});

/// Runs synthesis of a task with one checkpoint (bound by the caller, who owns the model) on
/// the evaluated object (its mesh, and its penetration_field when fitting has that term):
/// returns the synthesised clip with joints, joints_init and the fitted hand.
using SynthesizeFn = std::function<Sequence(const Sequence& task, const EvalObject& object)>;

/// Settings of the model methods.
struct ModelMethodOptions {
  /// For JointInitNet alone (synthesize fits the full model itself): set it to the
  /// synthesis's SynthesisOptions::fitting, so both rows are fitted alike.
  FitOptions fitting;
  bool joint_init = true;  ///< also the "JointInitNet alone" row
};

/// The full model ("name") and, with options.joint_init, "JointInitNet alone" (paper Table 3,
/// "w/o displacement"): the same checkpoint's initial joints with the displacement stage
/// skipped (synthesis's joints_init, out-of-reach frames relaxed as its joints), fitted with
/// fit_motion. `synth` must fit the hand (its joints and parameters are the full model's row).
MethodGroup model_methods(SynthesizeFn synth, const HandModel& hand, const std::string& name,
                          const std::string& description, const ModelMethodOptions& options = {});

/// The Table 3 switches of a model configuration in words, e.g. "r = 20 mm, FC mixer"; only
/// those that differ from the paper's full model are named ("full model" when none does).
std::string model_switches(const ModelConfig& config);

/// The relaxed-hand method group ("relaxed hand").
MethodGroup relaxed_hand_method(const HandModel& hand);

/// Settings of nearest-neighbour retrieval.
struct RetrievalOptions {
  CubeSensorConfig box;        ///< the cube sensor's box (side, offset); num_points unused
  int grid = 6;                ///< cells per side of the occupancy grid
  int surface_samples = 4000;  ///< object samples the descriptor is binned from
  int frame_step = 2;          ///< training frames 0, k, 2k, … enter the database
  int max_sequences = -1;      ///< the first N training clips (< 0: all)
  uint64_t seed = 0;
  bool progress = true;
};

/// Cube-sensor descriptor of one frame: the object's surface area (cm²) inside each cell of a
/// grid³ partition of the wrist-attached box, estimated from area-weighted template samples
/// (`samples`, #N by 3, each standing for `area_per_sample` m²) moved into the wrist frame
/// (paper Eq. 1). grid³ values, x fastest; all zero when nothing is inside the box. Unlike
/// the network's N-point draw it is deterministic and keeps the amount of surface.
Eigen::VectorXf cube_descriptor(const Points& samples, double area_per_sample,
                                const RigidTransform& object_pose, const RigidTransform& wrist_pose,
                                const CubeSensorConfig& box, int grid);

/// Nearest-neighbour retrieval (issue 6 baseline): a database of training frames (descriptor,
/// and the hand relative to the wrist: shape, local pose, orientation and wrist-joint offset in
/// the wrist frame); for each test frame the training frame with the nearest descriptor
/// (Euclidean) gives its hand, placed on the test wrist.
class NearestNeighbourRetrieval {
 public:
  /// Builds the database from the split `split` (normally "train") of `dataset`; left clips
  /// are mirrored to the right hand. Throws gears::Error naming the dataset when the split has
  /// no clip with hand parameters.
  NearestNeighbourRetrieval(const Dataset& dataset, const std::string& split,
                            const HandModel& right_hand, const RetrievalOptions& options = {});
  ~NearestNeighbourRetrieval();
  NearestNeighbourRetrieval(NearestNeighbourRetrieval&&) noexcept;
  NearestNeighbourRetrieval& operator=(NearestNeighbourRetrieval&&) noexcept;

  /// Frames in the database.
  int size() const;
  /// Clips the frames come from.
  int sequences() const;
  /// Every how many frames of a clip entered the database (RetrievalOptions::frame_step).
  int frame_step() const;
  /// Index (into the database, in build order) of the nearest frame per task frame.
  std::vector<int> nearest(const Sequence& task, const EvalObject& object) const;
  /// The retrieved hands placed on the task's wrists.
  HandMotion predict(const Sequence& task, const EvalObject& object) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// The retrieval method group ("nearest neighbour"); `retrieval` must outlive the group.
MethodGroup retrieval_method(const NearestNeighbourRetrieval& retrieval);

}  // namespace gears
