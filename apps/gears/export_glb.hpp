/// @file
/// @brief The animated .glb of a sequence file, shared by `gears export` and
/// `gears synthesize --glb`.
#pragma once

#include <string>

namespace gears {
struct Sequence;
struct TriangleMesh;
}  // namespace gears

namespace gears::cli {

struct GlbExportOptions {
  std::string hand_path;     ///< hand model (default: the open hand of the sequence's side)
  std::string compare_path;  ///< a second sequence of the same clip, drawn in another colour
  bool joints = true;        ///< the joint markers
  bool figures = true;       ///< penetration depth and contact heat per frame
  bool step = false;         ///< no blending between frames (STEP interpolation)
  bool rig = false;          ///< hands with hand_* keys as skinned rigs (hand_rig.hpp)
  /// The object's mesh as the caller read it already (synthesize), so that its file is not
  /// read, and its warnings logged, twice; null: read the sequence's obj_mesh.
  const TriangleMesh* object_mesh = nullptr;
};

/// Writes `out` (.glb) for `seq`, the sequence of the file `seq_path` (its obj_mesh is
/// resolved from that folder, in its obj_mesh_unit), and prints what it wrote.
void export_sequence_glb(const Sequence& seq, const std::string& seq_path, const std::string& out,
                         const GlbExportOptions& options);

}  // namespace gears::cli
