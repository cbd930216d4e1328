/// @file
/// @brief Evaluation reports: Markdown table (with the paper's Table 1 GRAB row beside), CSV
/// and JSON writers, and the JSON reader (round trip).
#pragma once

#include <string>

#include "gears/eval/evaluate.hpp"

namespace gears {

/// The paper's Table 1 figures of GEARS on GRAB (not measured on our data).
struct PaperFigures {
  double mpjpe = 7.24;                ///< mm
  double penetration_depth = 4.36;    ///< mm
  double intersection_volume = 2.24;  ///< cm³
  double contact_iou = 22.7;          ///< %
};

/// The Markdown report: the overall table (one row per method, then the paper's GRAB row,
/// labelled as such), the issue-6 ratio checks when the full model, JointInitNet alone and
/// the relaxed hand are present, the per-object table and the per-joint table (joints by
/// methods).
std::string report_markdown(const EvalReport& report);
/// Only the overall table with the paper's row (what the CLI prints).
std::string overall_table_markdown(const EvalReport& report);

/// CSV, one line per summary and per sequence: level (overall|object|sequence), method,
/// object, sequence, sequences, frames, mesh_frames, contact_frames, mpjpe_mm, pd_mm, iv_cm3,
/// ciou_pct, jitter_mm_per_frame2, contact_ratio_pct, then error_<joint>_mm for the 21 joints
/// (DESIGN §3 order, kJointNames), then held_frames and mpjpe_held_mm. NaN or a missing value
/// is written as an empty field.
std::string report_csv(const EvalReport& report);

/// JSON: dataset, split, options, methods, overall, per_object, sequences, paper_grab; each
/// summary and sequence also holds joint_error_mm (21 numbers), held_frames and mpjpe_held_mm
/// (all optional when read back: reports written before them parse).
/// NaN is written as null.
std::string report_json(const EvalReport& report);
/// Parses report_json's output back (null → NaN). Throws gears::Error naming `source` and
/// the key on a malformed document.
EvalReport parse_report_json(const std::string& text, const std::string& source = "report");

/// Writes DIR/report.md, DIR/report.csv and DIR/report.json atomically (creating DIR).
void write_report(const std::string& dir, const EvalReport& report);

}  // namespace gears
