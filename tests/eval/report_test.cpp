/// @file
/// @brief Reports: the JSON round trip keeps every number (NaN included), the CSV has one line
/// per summary and sequence, the Markdown table carries the paper's GRAB row and the checks.
#include "gears/eval/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gears/core/error.hpp"

using namespace gears;

namespace {

SequenceMetrics row(const std::string& method, const std::string& seq, const std::string& object,
                    double mpjpe, double ciou, int contact_frames) {
  SequenceMetrics r;
  r.method = method, r.sequence = seq, r.object = object;
  r.frames = 12, r.jitter_frames = 10, r.mesh_frames = 6, r.contact_frames = contact_frames;
  r.mpjpe = mpjpe, r.penetration_depth = mpjpe / 3, r.intersection_volume = mpjpe / 7;
  r.contact_iou = ciou, r.jitter = 0.123456789, r.contact_ratio = 50;
  r.held_frames = 6, r.mpjpe_held = mpjpe - 1;  // the last 6 frames, 1 mm better
  // 6 frames in the reach's last bin, 6 in the first held one (the held MPJPE).
  r.phase_frames.assign(kPhaseBins, 0);
  r.phase_mpjpe.assign(kPhaseBins, std::numeric_limits<double>::quiet_NaN());
  r.phase_frames[3] = r.phase_frames[4] = 6;
  r.phase_mpjpe[3] = mpjpe + 1, r.phase_mpjpe[4] = mpjpe - 1;
  // Joint k errs (k + 1) / 11 × MPJPE: their mean is the MPJPE.
  for (int k = 0; k < 21; ++k) r.joint_error.push_back(mpjpe * (k + 1) / 11.0);
  return r;
}

EvalReport sample_report() {
  EvalReport r;
  r.dataset = "/data/set, with comma";
  r.split = "test";
  r.options.frame_step = 3;
  r.options.voxel_pitch = 0.004;
  r.methods = {{"gears", "full"}, {"JointInitNet alone", "init"}, {"relaxed hand", "mean pose"}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const char* objects[] = {"mug", "box"};
  int i = 0;
  for (const MethodInfo& m : r.methods)
    for (const char* o : objects) {
      ++i;
      r.rows.push_back(row(m.name, std::string("shards/00000/") + o + ".npz", o, 2.5 * i,
                           i % 3 ? 10.0 * i : nan, i % 3 ? 4 : 0));
    }
  r.summarize_rows();
  return r;
}

void expect_same(double a, double b) {
  if (std::isnan(a)) {
    EXPECT_TRUE(std::isnan(b));
  } else {
    EXPECT_DOUBLE_EQ(a, b);
  }
}

}  // namespace

TEST(EvalReport, JsonRoundTripKeepsEveryNumber) {
  EvalReport r = sample_report();
  r.known_shape = false;
  ASSERT_EQ(r.overall.size(), 3u);
  ASSERT_EQ(r.per_object.size(), 6u);
  const EvalReport back = parse_report_json(report_json(r));
  EXPECT_EQ(back.dataset, r.dataset);
  EXPECT_EQ(back.split, r.split);
  EXPECT_FALSE(back.known_shape);
  EXPECT_EQ(back.options.frame_step, 3);
  EXPECT_DOUBLE_EQ(back.options.voxel_pitch, 0.004);
  ASSERT_EQ(back.methods.size(), r.methods.size());
  EXPECT_EQ(back.methods[1].name, "JointInitNet alone");
  ASSERT_EQ(back.rows.size(), r.rows.size());
  for (size_t i = 0; i < r.rows.size(); ++i) {
    EXPECT_EQ(back.rows[i].sequence, r.rows[i].sequence);
    EXPECT_EQ(back.rows[i].contact_frames, r.rows[i].contact_frames);
    expect_same(back.rows[i].mpjpe, r.rows[i].mpjpe);
    expect_same(back.rows[i].contact_iou, r.rows[i].contact_iou);
    expect_same(back.rows[i].jitter, r.rows[i].jitter);
    EXPECT_EQ(back.rows[i].joint_error, r.rows[i].joint_error);
    EXPECT_EQ(back.rows[i].held_frames, 6);
    expect_same(back.rows[i].mpjpe_held, r.rows[i].mpjpe_held);
    EXPECT_EQ(back.rows[i].phase_frames, r.rows[i].phase_frames);
    ASSERT_EQ(back.rows[i].phase_mpjpe.size(), size_t(kPhaseBins));
    for (int k = 0; k < kPhaseBins; ++k)
      expect_same(back.rows[i].phase_mpjpe[k], r.rows[i].phase_mpjpe[k]);
  }
  ASSERT_EQ(back.overall.size(), r.overall.size());
  for (size_t i = 0; i < r.overall.size(); ++i) {
    expect_same(back.overall[i].mpjpe, r.overall[i].mpjpe);
    expect_same(back.overall[i].contact_iou, r.overall[i].contact_iou);
    expect_same(back.overall[i].intersection_volume, r.overall[i].intersection_volume);
    EXPECT_EQ(back.overall[i].held_frames, 12);
    EXPECT_NEAR(back.overall[i].mpjpe_held, r.overall[i].mpjpe - 1, 1e-12);
    ASSERT_EQ(back.overall[i].phase_frames.size(), size_t(kPhaseBins));
    EXPECT_EQ(back.overall[i].phase_frames[3], 12);
    EXPECT_NEAR(back.overall[i].phase_mpjpe[3], r.overall[i].mpjpe + 1, 1e-12);
    EXPECT_TRUE(std::isnan(back.overall[i].phase_mpjpe[0]));
    ASSERT_EQ(back.overall[i].joint_error.size(), 21u);
    for (int k = 0; k < 21; ++k)
      EXPECT_NEAR(back.overall[i].joint_error[k], r.overall[i].mpjpe * (k + 1) / 11.0, 1e-9);
  }
  // Summaries recomputed from the parsed rows agree with the parsed summaries.
  EvalReport again = back;
  again.summarize_rows();
  for (size_t i = 0; i < r.per_object.size(); ++i) {
    EXPECT_EQ(again.per_object[i].object, back.per_object[i].object);
    expect_same(again.per_object[i].penetration_depth, back.per_object[i].penetration_depth);
  }
  EXPECT_THROW(parse_report_json("{\"format\": \"gears-eval-1\"}"), Error);
  EXPECT_THROW(parse_report_json("not json"), Error);
}

TEST(EvalReport, ReportsWithoutPerJointErrorsStillRead) {
  // Reports written before the per-joint errors: they read back without them, and the
  // Markdown leaves the per-joint table out.
  nlohmann::json j = nlohmann::json::parse(report_json(sample_report()));
  for (const char* part : {"overall", "per_object", "sequences"})
    for (nlohmann::json& s : j[part]) {
      s.erase("joint_error_mm");
      s.erase("held_frames");  // and before the held-frame MPJPE
      s.erase("mpjpe_held_mm");
      s.erase("phase_frames");  // and before the phase bins
      s.erase("phase_mpjpe_mm");
    }
  EvalReport old = parse_report_json(j.dump());
  EXPECT_TRUE(old.rows.front().joint_error.empty());
  EXPECT_EQ(old.rows.front().held_frames, 0);
  EXPECT_TRUE(std::isnan(old.rows.front().mpjpe_held));
  old.summarize_rows();
  EXPECT_TRUE(std::isnan(old.overall.front().mpjpe_held));
  EXPECT_TRUE(old.overall.front().joint_error.empty());
  EXPECT_EQ(report_markdown(old).find("## Per joint"), std::string::npos);
  EXPECT_TRUE(old.overall.front().phase_frames.empty());
  EXPECT_EQ(report_markdown(old).find("## By time from the grasp frame"), std::string::npos);
  j["sequences"][0]["joint_error_mm"] = "many";
  EXPECT_THROW(parse_report_json(j.dump()), Error);
}

TEST(EvalReport, CsvAndMarkdown) {
  const EvalReport r = sample_report();
  const std::string csv = report_csv(r);
  std::istringstream in(csv);
  std::string line;
  int lines = 0, overall = 0, sequences = 0;
  while (std::getline(in, line)) {
    ++lines;
    overall += line.rfind("overall,", 0) == 0;
    sequences += line.rfind("sequence,", 0) == 0;
  }
  EXPECT_EQ(lines, 1 + 3 + 6 + 6);
  EXPECT_EQ(overall, 3);
  EXPECT_EQ(sequences, 6);
  EXPECT_NE(csv.find(",contact_ratio_pct,error_wrist_mm,"), std::string::npos);
  EXPECT_NE(csv.find(",error_pinky_tip_mm,held_frames,mpjpe_held_mm\n"), std::string::npos);
  // gears: the mean of 2.5 and 5 mm, its pinky tip (joint 20) 21/11 of that.
  EXPECT_NE(csv.find("overall,gears,,,2,24,12,"), std::string::npos) << csv;
  const size_t gears_line = csv.find("overall,gears,");
  const std::string gears_row = csv.substr(gears_line, csv.find('\n', gears_line) - gears_line);
  EXPECT_EQ(std::count(gears_row.begin(), gears_row.end(), ','), 13 + 21 + 2);
  EXPECT_NE(gears_row.find(",7.15909091,"), std::string::npos) << gears_row;
  EXPECT_NE(gears_row.find(",12,2.75"), std::string::npos) << gears_row;  // held 1.5 and 4 mm

  const std::string md = report_markdown(r);
  EXPECT_NE(md.find("paper Table 1"), std::string::npos);
  EXPECT_NE(md.find("| 7.24 | – | 4.36 | 2.24 | 22.7 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| gears | 2 | 24 | 3.75 | 2.75 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Targets: gears against its baselines"), std::string::npos);
  EXPECT_NE(md.find("| JointInitNet alone |"), std::string::npos);
  // gears 2.5/5 mm vs init 7.5/10 mm: overall ratio 3.75 / 8.75 < 0.8, met.
  EXPECT_NE(md.find("| MPJPE gears / JointInitNet alone ≤ 0.8 | 0.429 | yes |"), std::string::npos)
      << md;
  // Held frames: gears 2.75 mm against 7.75 mm, a figure beside the checks rather than one.
  EXPECT_NE(md.find("| (not a check) MPJPE held gears / JointInitNet alone | 0.355 | – |"),
            std::string::npos)
      << md;
  // By phase: gears 4.75 mm before the grasp frame and 2.75 mm after, JointInitNet alone
  // 9.75 and 7.75 mm; the other bins have no frames.
  EXPECT_NE(md.find("| method | < -30 | -30…-20 | -20…-10 | -10…0 | 0…10 | 10…20 | 20…30 | ≥ 30 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| gears | – | – | – | 4.75 | 2.75 | – | – | – |"), std::string::npos) << md;
  EXPECT_NE(md.find("| *gears / JointInitNet alone* | *–* | *–* | *–* | *0.487* | *0.355* |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| *frames* | *0* | *0* | *0* | *12* | *12* | *0* | *0* | *0* |"),
            std::string::npos)
      << md;
  // Per joint: the thumb tip (joint 16) errs 17/11 of 3.75 (gears) and 8.75 mm (init).
  EXPECT_NE(md.find("| joint | gears | JointInitNet alone | relaxed hand |"), std::string::npos);
  EXPECT_NE(md.find("| thumb_tip | 5.8 | 13.5 |"), std::string::npos) << md;

  const std::filesystem::path dir = std::filesystem::path(GEARS_BINARY_DIR) / "tmp_eval_report";
  std::filesystem::remove_all(dir);
  write_report(dir.string(), r);
  for (const char* f : {"report.md", "report.csv", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  std::ifstream j(dir / "report.json");
  std::stringstream ss;
  ss << j.rdbuf();
  EXPECT_EQ(parse_report_json(ss.str()).rows.size(), r.rows.size());
}
