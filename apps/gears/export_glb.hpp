/// @file
/// @brief The animated .glb of a sequence file, shared by `gears export` and
/// `gears synthesize --glb`.
#pragma once

#include <string>

namespace gears::cli {

struct GlbExportOptions {
  std::string hand_path;     ///< hand model (default: the open hand of the sequence's side)
  std::string compare_path;  ///< a second sequence of the same clip, drawn in another colour
  bool joints = true;        ///< the joint markers
  bool figures = true;       ///< penetration depth and contact heat per frame
  bool step = false;         ///< no blending between frames (STEP morph interpolation)
};

/// Writes `out` (.glb) for the sequence file `seq_path` (its mesh resolved from its folder)
/// and prints what it wrote.
void export_sequence_glb(const std::string& seq_path, const std::string& out,
                         const GlbExportOptions& options);

}  // namespace gears::cli
