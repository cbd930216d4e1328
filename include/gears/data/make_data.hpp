/// @file
/// @brief `gears make-data`: objects → static grasps → sequences (paper §3.5) → a sharded,
/// resumable, byte-reproducible dataset (DESIGN §4); merging of array-job shards; the static
/// grasp file format.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "gears/data/grasp_synthesis.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/io/mesh_io.hpp"

namespace gears {

/// Makes up to `count` grasps of one object (template frame) with a right hand. The default
/// calls synthesize_grasps; tests substitute cheap ones.
using GraspSource = std::function<std::vector<StaticGrasp>(
    const HandModel& hand, const TriangleMesh& object, const std::string& name, int count,
    uint64_t seed, GraspSynthesisStats* stats)>;

/// Every setting of make_data. The generator settings (everything that changes the bytes) go
/// into dataset.json; a resumed or sharded run must use the same ones.
struct MakeDataOptions {
  std::string output;  ///< dataset folder (created)

  // Objects: exactly one source.
  int num_objects = 0;  ///< procedural objects, `kinds` cycling
  /// Procedural kinds to cycle through (object_kind_name names); empty: every kind.
  std::vector<std::string> kinds;
  std::string objects_dir;                 ///< every mesh in this folder (recursively)
  LengthUnit unit = LengthUnit::kMetre;    ///< unit of the files in objects_dir
  std::vector<std::string> static_grasps;  ///< static grasp files (one object each)

  int grasps_per_object = 8;  ///< grasps synthesised per object (static files: 0 = all)
  /// Paper §4.1, "transferring grasps to objects of varying sizes": this many resized copies
  /// of every training object (validation and test objects are never copied), each holding
  /// its source's grasps carried over by transfer_grasps. 0: none.
  int size_transfers = 0;
  double transfer_min_scale = 0.8;  ///< a copy's scale is log-uniform in [min, max]
  double transfer_max_scale = 1.25;
  int sequences_per_grasp = 1;  ///< reaches per grasp (different noise, placement, carry)
  bool left_hands = true;       ///< also write every clip mirrored, as a left hand
  uint64_t seed = 0;
  std::string hand;            ///< right hand file; empty: assets/hands/open_right.npz, or
                               ///< the generated open hand when the asset is absent
  double min_size = 0.02;      ///< m, procedural sizes: log-normal, median 8 cm, σ_log 0.5,
  double max_size = 0.30;      ///< clipped to [min_size, max_size]
  int object_resolution = 96;  ///< marching-cubes samples along an object's largest extent
  int objects_per_shard = 4;
  double val_fraction = 0.1;   ///< share of objects held out for validation
  double test_fraction = 0.1;  ///< and for testing (at least one each from 3 objects on)
  /// Make only the objects of these splits ("train", "val", "test"; empty: all), e.g. the test
  /// split alone to evaluate on. The splits are drawn as in a full run and every object keeps
  /// its seeds, so the clips made are the same as a full run's.
  std::vector<std::string> only_splits;

  // Run control (not generator settings).
  int shard_index = 0;  ///< --shard i/N: this job makes shards k with k mod N = i
  int shard_count = 1;
  bool resume = false;   ///< continue a killed run: keep complete shards, redo the rest
  bool progress = true;  ///< progress bar on stderr

  SequenceSynthesisOptions sequence;
  /// count is set from grasps_per_object and reach_distance from `sequence`. betas_std draws
  /// each candidate's hand shape; the sequences keep the shape their grasp was made with.
  GraspSynthesisOptions grasp = default_grasp_options();

  /// make-data's grasp settings: GraspSynthesisOptions' with hand shapes varied
  /// (betas_std = 1, the open hand's components being in units of their population σ).
  static GraspSynthesisOptions default_grasp_options();

  GraspSource grasp_source;                    ///< empty: synthesize_grasps
  std::function<void(int shard)> after_shard;  ///< called when a shard is complete (tests)

  /// Throws gears::Error naming the option when a value is out of range or the object
  /// sources are not exactly one.
  void validate() const;
};

/// What a make_data run did (the figures of this job's shards).
struct MakeDataSummary {
  int objects = 0;
  int shards_made = 0;
  int shards_skipped = 0;               ///< complete already (resume)
  int grasps = 0;                       ///< static grasps used (transferred ones included)
  int grasp_candidates = 0;             ///< candidates optimised by grasp synthesis
  int attempted = 0;                    ///< right-hand sequences synthesised
  int accepted = 0;                     ///< of them kept (each also mirrored when left_hands)
  std::map<std::string, int> rejected;  ///< by SequenceReject name
  std::map<std::string, int> sequences_per_split;  ///< files written, both sides
  double grasp_seconds = 0;                        ///< in grasp synthesis
  double sequence_seconds = 0;                     ///< in sequence synthesis and writing
  double seconds = 0;
  /// A multi-line report: counts per split, acceptance, rates, grasp-quality distribution.
  std::string text() const;
};

/// Runs make-data (see docs/DATA.md). Writes DIR/dataset.json first, then each shard's
/// sequence files and, last, its index.json (temporary name, then rename), so a killed run
/// loses at most the shards in progress; rerun with resume to finish. A complete single-job
/// run ends by rewriting dataset.json with "complete": true and the run's summary. Same
/// options → byte-identical folder. Throws gears::Error on bad options, an existing dataset
/// without resume, or a resume with other generator settings.
MakeDataSummary make_data(const MakeDataOptions& options);

/// Joins the folders of a sharded run (`--shard i/N` jobs) into `output`: checks that they
/// share the generator settings, copies every complete shard, object mesh and hand file, and
/// writes the complete dataset.json — the same bytes as one unsharded run. Throws when a
/// shard is missing from every part or the parts disagree.
void merge_datasets(const std::string& output, const std::vector<std::string>& parts);

/// Static grasp file (what `gears grasp` writes, what `--static-grasps` reads), an .npz:
/// `betas (N,S)`, `orient (N,3)`, `pose (N,45)`, `transl (N,3)` float32 (DESIGN §4 hand
/// conventions, object template frame), `obj_mesh` (0-d string, mesh path relative to the
/// file), optional `object` (0-d string name), `side` (0-d 'right'/'left', default right),
/// `penetration_depth (N)` m, `intersection_volume (N)` m³, `contact_fingers (N)` int32
/// FingerBit sets, `stability (N)`, `type (N)` strings.
struct StaticGraspFile {
  std::string obj_mesh;  ///< as stored (relative to the file)
  /// Length unit of the obj_mesh file ("m", "cm" or "mm"); "" when the file does not say, and
  /// make-data then reads the mesh in its --unit.
  std::string obj_mesh_unit;
  std::string object;  ///< name ("" when absent)
  std::vector<StaticGrasp> grasps;
};

/// Reads a static grasp file; throws gears::Error naming the file and key.
StaticGraspFile read_static_grasps(const std::string& path);
/// Writes one atomically. Every grasp must have the same side and number of betas.
void write_static_grasps(const std::string& path, const StaticGraspFile& file);

}  // namespace gears
