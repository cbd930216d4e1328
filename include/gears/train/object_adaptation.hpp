/// @file
/// @brief Adapting a trained model to one object (not in the paper; `gears adapt`): gears
/// synthesises static grasps of the object's mesh itself, makes reach-and-carry clips of them
/// (paper §3.5), and fine-tunes the displacement stage on those clips with the JointInitNet
/// frozen, so that it learns the corrections that network needs on this shape. Only the mesh
/// is used: no motion of the object's own is needed.
#pragma once

#include <string>

#include "gears/data/make_data.hpp"

namespace gears {

struct Checkpoint;
struct TriangleMesh;

struct ObjectAdaptationOptions {
  std::string mesh;    ///< the object's mesh file (its template frame; `data.unit` its unit)
  std::string model;   ///< the checkpoint adapted (e.g. the shipped model)
  std::string output;  ///< the adapted checkpoint written
  /// Work folder: the object's copy, the clips (`data/`) and the training run (`run/`), kept so
  /// that a killed adaptation resumes where it stopped. Empty: `output` + ".work".
  std::string work_dir;
  /// Static grasps synthesised (each gives data.sequences_per_grasp clips). The default is the
  /// best recipe measured (docs/CONFIG.md, "Adapting to an object": 240 grasps, one right-hand
  /// reach each, 8 epochs; 120 grasps and 6 epochs gained less, 40 grasps made two scans worse).
  int grasps = 240;
  int epochs = 8;  ///< one cosine cycle
  double lr = 1.5e-4, lr_min = 1e-5;
  int threads = 0;  ///< torch threads (0: all cores)
  /// make-data's settings for the clips (hand, sequence options, grasp options, seed...);
  /// output, objects_dir, grasps_per_object and resume are set by adapt_to_object. The
  /// default makes one reach per grasp, right hands only.
  MakeDataOptions data = default_data();
  bool progress = true;

  static MakeDataOptions default_data();
  /// Throws gears::Error naming the option when a value is out of range or a file is missing.
  void validate() const;
};

struct ObjectAdaptationResult {
  std::string object;                                  ///< the object's name in the clips
  int grasps = 0;                                      ///< static grasps made
  int clips = 0;                                       ///< training clips (both hands)
  double first_epoch_mpjpe = 0, last_epoch_mpjpe = 0;  ///< m, training clips, refined joints
  double init_mpjpe = 0;  ///< m, training clips, the frozen JointInitNet's joints
  double seconds = 0;
};

/// Makes (or, after a kill, finishes) the clips of `options.mesh`, fine-tunes `options.model`
/// on them with its JointInitNet frozen (Trainer with init_from and freeze_init) and writes the
/// last epoch's checkpoint to `options.output`, its meta recording `adapted_to` (object, mesh,
/// grasps, clips, base model). Throws gears::Error when no grasp of the object is accepted.
ObjectAdaptationResult adapt_to_object(const ObjectAdaptationOptions& options);

/// Empty when `checkpoint` was not adapted to an object (no `adapted_to` in its meta, or one
/// written before the mesh's vertex and face counts and bounding box were recorded) or was
/// adapted to a mesh like `mesh` (the same counts, the box's corners within 1 mm); else a
/// message naming the object it was adapted to and how `mesh` differs. `mesh` is in metres.
std::string adapted_to_other_mesh(const Checkpoint& checkpoint, const TriangleMesh& mesh);

}  // namespace gears
