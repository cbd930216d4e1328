/// @file
/// @brief Report writers (Markdown, CSV, JSON) and the JSON reader.
#include "gears/eval/report.hpp"

#include "report_rows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/format.hpp"
#include "gears/core/joints.hpp"
#include "gears/io/atomic_file.hpp"
#include "gears/io/json.hpp"

namespace fs = std::filesystem;

namespace gears {

namespace {

// A figure of the tables: "–" where a method has none (no frames of that kind).
std::string cell(double v, int digits) {
  return std::isfinite(v) ? fixed(v, digits) : "–";
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

/// A number of key `key` (null → NaN, number's inverse).
double as_number(const nlohmann::json& v, const char* key, const std::string& where) {
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  GEARS_CHECK(v.is_number(), where, ": key '", key, "' must hold a number or null");
  return v.get<double>();
}

double read_number(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json* v = detail::json_find(j, key, where);
  GEARS_CHECK(v, where, ": missing key '", key, "'");
  return as_number(*v, key, where);
}

int read_int(const nlohmann::json& j, const char* key, const std::string& where) {
  return get_required<int>(j, key, where);
}

std::string read_string(const nlohmann::json& j, const char* key, const std::string& where) {
  return get_required<std::string>(j, key, where);
}

nlohmann::json numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}

/// An optional array of numbers (absent in reports written before it existed).
std::vector<double> read_numbers(const nlohmann::json& j, const char* key,
                                 const std::string& where) {
  const nlohmann::json* v = detail::json_find(j, key, where);
  if (!v) return {};
  GEARS_CHECK(v->is_array(), where, ": key '", key, "' must be an array");
  std::vector<double> out;
  for (const nlohmann::json& x : *v) out.push_back(as_number(x, key, where));
  return out;
}

/// An optional array of integers (absent in reports written before it existed).
std::vector<int> read_ints(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json* v = detail::json_find(j, key, where);
  if (!v) return {};
  GEARS_CHECK(v->is_array(), where, ": key '", key, "' must be an array");
  std::vector<int> out;
  for (const nlohmann::json& x : *v) {
    GEARS_CHECK(x.is_number_integer(), where, ": key '", key, "' must hold integers");
    out.push_back(x.get<int>());
  }
  return out;
}

/// The held-frame MPJPE, absent in reports written before it existed (then 0 frames, NaN).
void read_held(const nlohmann::json& j, const std::string& where, int& frames, double& mpjpe) {
  frames = detail::json_find(j, "held_frames", where) ? read_int(j, "held_frames", where) : 0;
  mpjpe =
      frames ? read_number(j, "mpjpe_held_mm", where) : std::numeric_limits<double>::quiet_NaN();
}

/// The metric keys a sequence row and a summary share (DESIGN §6), written into `j`.
template <class Metrics>
void put_metrics(nlohmann::json& j, const Metrics& m) {
  j["frames"] = m.frames;
  j["jitter_frames"] = m.jitter_frames;
  j["mesh_frames"] = m.mesh_frames;
  j["contact_frames"] = m.contact_frames;
  j["mpjpe_mm"] = number(m.mpjpe);
  j["held_frames"] = m.held_frames;
  j["mpjpe_held_mm"] = number(m.mpjpe_held);
  j["pd_mm"] = number(m.penetration_depth);
  j["iv_cm3"] = number(m.intersection_volume);
  j["ciou_pct"] = number(m.contact_iou);
  j["jitter_mm_per_frame2"] = number(m.jitter);
  j["contact_ratio_pct"] = number(m.contact_ratio);
  j["joint_error_mm"] = numbers(m.joint_error);
  if (!m.phase_frames.empty()) {
    j["phase_frames"] = m.phase_frames;
    j["phase_mpjpe_mm"] = numbers(m.phase_mpjpe);
  }
}

/// put_metrics' inverse.
template <class Metrics>
void get_metrics(const nlohmann::json& j, const std::string& where, Metrics& m) {
  m.method = read_string(j, "method", where);
  m.object = read_string(j, "object", where);
  m.frames = read_int(j, "frames", where);
  m.jitter_frames = read_int(j, "jitter_frames", where);
  m.mesh_frames = read_int(j, "mesh_frames", where);
  m.contact_frames = read_int(j, "contact_frames", where);
  m.mpjpe = read_number(j, "mpjpe_mm", where);
  read_held(j, where, m.held_frames, m.mpjpe_held);
  m.penetration_depth = read_number(j, "pd_mm", where);
  m.intersection_volume = read_number(j, "iv_cm3", where);
  m.contact_iou = read_number(j, "ciou_pct", where);
  m.jitter = read_number(j, "jitter_mm_per_frame2", where);
  m.contact_ratio = read_number(j, "contact_ratio_pct", where);
  m.joint_error = read_numbers(j, "joint_error_mm", where);
  m.phase_frames = read_ints(j, "phase_frames", where);
  m.phase_mpjpe = read_numbers(j, "phase_mpjpe_mm", where);
  GEARS_CHECK(m.phase_frames.size() == m.phase_mpjpe.size() &&
                  (m.phase_frames.empty() || m.phase_frames.size() == size_t(kPhaseBins)),
              where, ": keys 'phase_frames' and 'phase_mpjpe_mm' must hold ", kPhaseBins,
              " values each");
}

nlohmann::json summary_json(const MetricSummary& s) {
  nlohmann::json j = {{"method", s.method}, {"object", s.object}, {"sequences", s.sequences}};
  put_metrics(j, s);
  return j;
}

MetricSummary summary_from(const nlohmann::json& j, const std::string& where) {
  MetricSummary s;
  get_metrics(j, where, s);
  s.sequences = read_int(j, "sequences", where);
  return s;
}

nlohmann::json row_json(const SequenceMetrics& r) {
  nlohmann::json j = {{"method", r.method}, {"sequence", r.sequence}, {"object", r.object}};
  put_metrics(j, r);
  return j;
}

SequenceMetrics row_from(const nlohmann::json& j, const std::string& where) {
  SequenceMetrics r;
  get_metrics(j, where, r);
  r.sequence = read_string(j, "sequence", where);
  return r;
}

const nlohmann::json& array_at(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json* v = detail::json_find(j, key, where);
  GEARS_CHECK(v && v->is_array(), where, ": key '", key, "' must be an array");
  return *v;
}

const MetricSummary* find_overall(const EvalReport& r, const std::string& method) {
  for (const MetricSummary& s : r.overall)
    if (s.method == method) return &s;
  return nullptr;
}

std::string table_header() {
  return "| method | sequences | frames | MPJPE (mm) ↓ | MPJPE held (mm) ↓ | PD (mm) ↓ | "
         "IV (cm³) ↓ | C-IoU (%) ↑ | jitter (mm/frame²) ↓ | contact ratio (%) |\n"
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
}

std::string table_row(const std::string& label, const MetricSummary& s) {
  std::ostringstream o;
  o << "| " << label << " | " << s.sequences << " | " << s.frames << " | " << cell(s.mpjpe, 2)
    << " | " << cell(s.mpjpe_held, 2) << " | " << cell(s.penetration_depth, 2) << " | "
    << cell(s.intersection_volume, 2) << " | " << cell(s.contact_iou, 1) << " | "
    << cell(s.jitter, 2) << " | " << cell(s.contact_ratio, 1) << " |\n";
  return o.str();
}

/// The per-joint table: one row per joint, one column per method with per-joint errors (the
/// ground truth, zero everywhere, left out); empty when no method has them.
std::string per_joint_markdown(const EvalReport& report) {
  std::vector<const MetricSummary*> cols;
  for (const MetricSummary& s : report.overall)
    if (s.joint_error.size() == kJointNames.size() && s.method != "ground truth")
      cols.push_back(&s);
  if (cols.empty()) return "";
  std::ostringstream o;
  o << "\n## Per joint\n\nMean position error of each joint over all frames (mm; DESIGN §3 "
       "order).\n\n| joint |";
  for (const MetricSummary* s : cols) o << " " << s->method << " |";
  o << "\n|---|";
  for (size_t i = 0; i < cols.size(); ++i) o << "---:|";
  o << "\n";
  for (size_t k = 0; k < kJointNames.size(); ++k) {
    o << "| " << kJointNames[k] << " |";
    for (const MetricSummary* s : cols) o << " " << cell(s->joint_error[k], 1) << " |";
    o << "\n";
  }
  return o.str();
}

/// The label of phase bin k: frames from the grasp frame.
std::string phase_label(int k) {
  if (k == 0) return "< " + std::to_string(phase_bin_start(1));
  if (k == kPhaseBins - 1) return "≥ " + std::to_string(phase_bin_start(k));
  return std::to_string(phase_bin_start(k)) + "…" + std::to_string(phase_bin_start(k + 1));
}

/// MPJPE by phase bin, one row per method that has them (the ground truth left out), and the
/// full model's ratio to JointInitNet alone when both are there; empty when no method has them.
std::string phases_markdown(const EvalReport& report) {
  std::vector<const MetricSummary*> rows;
  const MetricSummary *full = nullptr, *init = nullptr;
  for (const MetricSummary& s : report.overall) {
    if (s.phase_mpjpe.size() != size_t(kPhaseBins) || s.method == "ground truth") continue;
    rows.push_back(&s);
    if (s.method == "gears") full = &s;
    if (s.method == "JointInitNet alone") init = &s;
  }
  if (rows.empty()) return "";
  std::ostringstream o;
  o << "## By time from the grasp frame\n\nMPJPE (mm) over the frames that many frames after "
       "each clip's grasp frame (negative: the reach before it), in bins of "
    << kPhaseBinFrames << "; the last row counts the frames.\n\n| method |";
  for (int k = 0; k < kPhaseBins; ++k) o << " " << phase_label(k) << " |";
  o << "\n|---|";
  for (int k = 0; k < kPhaseBins; ++k) o << "---:|";
  o << "\n";
  for (const MetricSummary* s : rows) {
    o << "| " << s->method << " |";
    for (int k = 0; k < kPhaseBins; ++k) o << " " << cell(s->phase_mpjpe[k], 2) << " |";
    o << "\n";
  }
  if (full && init) {
    o << "| *gears / JointInitNet alone* |";
    for (int k = 0; k < kPhaseBins; ++k)
      o << " *" << cell(full->phase_mpjpe[k] / init->phase_mpjpe[k], 3) << "* |";
    o << "\n";
  }
  o << "| *frames* |";
  for (int k = 0; k < kPhaseBins; ++k) o << " *" << rows.front()->phase_frames[k] << "* |";
  o << "\n";
  return o.str();
}

}  // namespace

std::string overall_table_markdown(const EvalReport& report) {
  std::ostringstream o;
  o << table_header();
  for (const MetricSummary& s : report.overall) o << table_row(s.method, s);
  const PaperFigures p;
  o << "| *GEARS, paper Table 1 — GRAB, not this data* | – | – | " << cell(p.mpjpe, 2) << " | – | "
    << cell(p.penetration_depth, 2) << " | " << cell(p.intersection_volume, 2) << " | "
    << cell(p.contact_iou, 1) << " | – | – |\n";
  return o.str();
}

std::string report_markdown(const EvalReport& report) {
  std::ostringstream o;
  o << "# gears eval\n\n"
    << "Dataset `" << report.dataset << "`, split `" << report.split << "`. Hand shape "
    << (report.known_shape ? "known (each clip's hand_betas given to every method)"
                           : "unknown (every method predicts the mean hand; fitting finds the "
                             "shape)")
    << ". Voxel pitch " << cell(report.options.voxel_pitch * 1e3, 1) << " mm, contact threshold "
    << cell(report.options.contact_threshold * 1e3, 1) << " mm, mesh metrics (PD, IV, C-IoU, "
    << "contact ratio) on "
    << (report.options.frame_step == 1
            ? std::string("every frame")
            : "frames 0, k, 2k, … (k = " + std::to_string(report.options.frame_step) + ")")
    << ". Every figure is a mean over all frames pooled (sequences weighted by their "
       "frames); C-IoU over the frames whose ground truth has contact. The last row is the "
       "paper's figure for GEARS on GRAB (Table 1), for scale only: other data, other hand "
       "model.\n\n";
  o << overall_table_markdown(report) << "\n";
  o << "Methods:\n\n";
  for (const MethodInfo& m : report.methods)
    o << "- **" << m.name << "**: " << m.description << "\n";
  o << "\n";

  const MetricSummary* full = find_overall(report, "gears");
  const MetricSummary* init = find_overall(report, "JointInitNet alone");
  const MetricSummary* relaxed = find_overall(report, "relaxed hand");
  if (full && init && relaxed) {
    auto check = [](bool ok) { return ok ? "yes" : "**no**"; };
    const double r_init = full->mpjpe / init->mpjpe, r_relaxed = full->mpjpe / relaxed->mpjpe;
    o << "## Targets: gears against its baselines\n\n"
      << "The acceptance targets of gears' shipped model (its development's issue 6), for any "
         "model evaluated with these baselines.\n\n"
      << "| check | value | met |\n|---|---:|---|\n"
      << "| MPJPE gears / JointInitNet alone ≤ 0.8 | " << cell(r_init, 3) << " | "
      << check(r_init <= 0.8) << " |\n"
      << "| MPJPE gears / relaxed hand ≤ 0.5 | " << cell(r_relaxed, 3) << " | "
      << check(r_relaxed <= 0.5) << " |\n"
      << "| (not a check) MPJPE held gears / JointInitNet alone | "
      << cell(full->mpjpe_held / init->mpjpe_held, 3) << " | – |\n"
      << "| PD gears ≤ JointInitNet alone (mm) | " << cell(full->penetration_depth, 2) << " vs "
      << cell(init->penetration_depth, 2) << " | "
      << check(full->penetration_depth <= init->penetration_depth) << " |\n"
      << "| IV gears ≤ JointInitNet alone (cm³) | " << cell(full->intersection_volume, 2) << " vs "
      << cell(init->intersection_volume, 2) << " | "
      << check(full->intersection_volume <= init->intersection_volume) << " |\n"
      << "| C-IoU gears > JointInitNet alone (%) | " << cell(full->contact_iou, 1) << " vs "
      << cell(init->contact_iou, 1) << " | " << check(full->contact_iou > init->contact_iou)
      << " |\n\n";
  }

  if (const std::string phases = phases_markdown(report); !phases.empty()) o << phases << "\n";
  o << "## Per object\n\n"
    << "| object | method | sequences | frames | MPJPE (mm) | MPJPE held (mm) | PD (mm) | "
       "IV (cm³) | C-IoU (%) | jitter (mm/frame²) | contact ratio (%) |\n"
       "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  std::vector<std::string> objects;
  for (const MetricSummary& s : report.per_object)
    if (std::find(objects.begin(), objects.end(), s.object) == objects.end())
      objects.push_back(s.object);
  std::sort(objects.begin(), objects.end());
  for (const std::string& name : objects)
    for (const MetricSummary& s : report.per_object)
      if (s.object == name) o << "| " << name << " " << table_row(s.method, s);
  o << per_joint_markdown(report);
  return o.str();
}

namespace {

/// One sequence's row with the fields of a summary (one sequence), for the CSV's one layout.
MetricSummary as_summary(const SequenceMetrics& r) {
  MetricSummary s;
  s.method = r.method;
  s.object = r.object;
  s.sequences = 1;
  s.frames = r.frames;
  s.held_frames = r.held_frames;
  s.jitter_frames = r.jitter_frames;
  s.mesh_frames = r.mesh_frames;
  s.contact_frames = r.contact_frames;
  s.mpjpe = r.mpjpe;
  s.mpjpe_held = r.mpjpe_held;
  s.penetration_depth = r.penetration_depth;
  s.intersection_volume = r.intersection_volume;
  s.contact_iou = r.contact_iou;
  s.jitter = r.jitter;
  s.contact_ratio = r.contact_ratio;
  s.joint_error = r.joint_error;
  s.phase_frames = r.phase_frames;
  s.phase_mpjpe = r.phase_mpjpe;
  return s;
}

}  // namespace

std::string report_csv(const EvalReport& report) {
  std::ostringstream o;
  o << "level,method,object,sequence,sequences,frames,mesh_frames,contact_frames,mpjpe_mm,pd_mm,"
       "iv_cm3,ciou_pct,jitter_mm_per_frame2,contact_ratio_pct";
  for (const char* name : kJointNames) o << ",error_" << name << "_mm";
  o << ",held_frames,mpjpe_held_mm\n";
  auto line = [&](const std::string& level, const MetricSummary& s, const std::string& sequence) {
    o << level << ',' << csv_field(s.method) << ',' << csv_field(s.object) << ','
      << csv_field(sequence) << ',' << s.sequences << ',' << s.frames << ',' << s.mesh_frames << ','
      << s.contact_frames << ',' << csv_number(s.mpjpe) << ',' << csv_number(s.penetration_depth)
      << ',' << csv_number(s.intersection_volume) << ',' << csv_number(s.contact_iou) << ','
      << csv_number(s.jitter) << ',' << csv_number(s.contact_ratio);
    for (size_t k = 0; k < kJointNames.size(); ++k)
      o << ',' << (k < s.joint_error.size() ? csv_number(s.joint_error[k]) : std::string());
    o << ',' << s.held_frames << ',' << csv_number(s.mpjpe_held) << '\n';
  };
  for (const MetricSummary& s : report.overall) line("overall", s, "");
  for (const MetricSummary& s : report.per_object) line("object", s, "");
  for (const SequenceMetrics& r : report.rows) line("sequence", as_summary(r), r.sequence);
  return o.str();
}

std::string report_json(const EvalReport& report) {
  nlohmann::json j;
  j["format"] = "gears-eval-1";
  j["dataset"] = report.dataset;
  j["split"] = report.split;
  j["options"] = {{"voxel_pitch_m", report.options.voxel_pitch},
                  {"contact_threshold_m", report.options.contact_threshold},
                  {"frame_step", report.options.frame_step},
                  {"contact_samples", report.options.contact_samples},
                  {"seed", report.options.seed},
                  {"known_shape", report.known_shape}};
  j["aggregation"] = "mean over all frames pooled (sequences weighted by frames)";
  j["methods"] = nlohmann::json::array();
  for (const MethodInfo& m : report.methods)
    j["methods"].push_back({{"name", m.name}, {"description", m.description}});
  j["overall"] = nlohmann::json::array();
  for (const MetricSummary& s : report.overall) j["overall"].push_back(summary_json(s));
  j["per_object"] = nlohmann::json::array();
  for (const MetricSummary& s : report.per_object) j["per_object"].push_back(summary_json(s));
  j["sequences"] = nlohmann::json::array();
  for (const SequenceMetrics& r : report.rows) j["sequences"].push_back(row_json(r));
  const PaperFigures p;
  j["paper_grab"] = {{"source", "GEARS paper, Table 1, GRAB (not this data)"},
                     {"mpjpe_mm", p.mpjpe},
                     {"pd_mm", p.penetration_depth},
                     {"iv_cm3", p.intersection_volume},
                     {"ciou_pct", p.contact_iou}};
  return j.dump(2) + "\n";
}

EvalReport parse_report_json(const std::string& text, const std::string& source) {
  const nlohmann::json j = parse_json(text, source);
  GEARS_CHECK(j.is_object(), source, ": not a JSON object");
  GEARS_CHECK(get_required<std::string>(j, "format", source) == "gears-eval-1", source,
              ": unknown report format");
  EvalReport r;
  r.dataset = read_string(j, "dataset", source);
  r.split = read_string(j, "split", source);
  const nlohmann::json* o = detail::json_find(j, "options", source);
  GEARS_CHECK(o && o->is_object(), source, ": key 'options' must be an object");
  r.options.voxel_pitch = get_required<double>(*o, "voxel_pitch_m", source);
  r.options.contact_threshold = get_required<float>(*o, "contact_threshold_m", source);
  r.options.frame_step = get_required<int>(*o, "frame_step", source);
  r.options.contact_samples = get_required<int>(*o, "contact_samples", source);
  r.options.seed = get_required<uint64_t>(*o, "seed", source);
  r.known_shape = get_or<bool>(*o, "known_shape", true, source);
  for (const nlohmann::json& m : array_at(j, "methods", source))
    r.methods.push_back({read_string(m, "name", source), read_string(m, "description", source)});
  for (const nlohmann::json& s : array_at(j, "overall", source))
    r.overall.push_back(summary_from(s, source + " overall"));
  for (const nlohmann::json& s : array_at(j, "per_object", source))
    r.per_object.push_back(summary_from(s, source + " per_object"));
  for (const nlohmann::json& s : array_at(j, "sequences", source))
    r.rows.push_back(row_from(s, source + " sequences"));
  return r;
}

void write_report(const std::string& dir, const EvalReport& report) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  GEARS_CHECK(!ec && fs::is_directory(dir), "eval: cannot create report folder ", dir, ": ",
              ec.message());
  write_file_atomic((fs::path(dir) / "report.md").string(), report_markdown(report));
  write_file_atomic((fs::path(dir) / "report.csv").string(), report_csv(report));
  write_file_atomic((fs::path(dir) / "report.json").string(), report_json(report));
}

namespace eval_detail {

nlohmann::json sequence_row_json(const SequenceMetrics& row) {
  return row_json(row);
}

SequenceMetrics sequence_row_from_json(const nlohmann::json& j, const std::string& where) {
  return row_from(j, where);
}

}  // namespace eval_detail

}  // namespace gears
