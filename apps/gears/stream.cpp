/// @file
/// @brief `gears stream --mesh OBJ`: live synthesis over a pipe (VR, teleoperation). Frames
/// come in on stdin as JSON lines, finished hand poses go out on stdout as JSON lines, with the
/// StreamingSynthesizer's bounded look-ahead.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/io/json.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/sequence_io.hpp"
#include "gears/synth/streaming.hpp"

namespace gears::cli {

namespace {

struct StreamArgs {
  std::string mesh, unit = "m", side = "right", model, hand, record;
  double fps = 30.0;
  int lookahead = 0;
  std::vector<float> betas;
  bool no_fit = false;
};

/// Key `key` of an input line as 3 numbers, or `fallback` when the line leaves it out.
Vec3d vec3(const nlohmann::json& line, const char* key, const Vec3d& fallback, long number) {
  if (!line.contains(key)) return fallback;
  const auto x = json_triple(line[key], key, "stdin line " + std::to_string(number));
  return Vec3d(x[0], x[1], x[2]);  // finite: JSON has no NaN, and parse_json refuses overflow
}

/// Floats as JSON numbers of 7 significant digits (a float's), "0.08" rather than the double
/// nearest to the float, "0.07999999821186066".
nlohmann::json numbers(const float* v, Eigen::Index n) {
  nlohmann::json out = nlohmann::json::array();
  char buf[32];
  for (Eigen::Index i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%.7g", static_cast<double>(v[i]));
    out.push_back(std::strtod(buf, nullptr));
  }
  return out;
}

nlohmann::json row(const Eigen::Ref<const Eigen::RowVectorXf>& r) {
  return numbers(r.data(), r.size());
}

/// One JSON line per finished frame: its index, the input frame whose arrival made it final
/// (`answered_at`, null for the frames the end of the stream finished), 21 joints (DESIGN §3
/// order, metres) and, when fitting, the hand's parameters (DESIGN §4 keys).
void write_frames(const Sequence& s, int first, int answered_at) {
  for (int t = 0; t < s.num_frames(); ++t) {
    nlohmann::json out = {{"frame", first + t}};
    out["answered_at"] = answered_at >= 0 ? nlohmann::json(answered_at) : nlohmann::json();
    nlohmann::json joints = nlohmann::json::array();
    for (int j = 0; j < kNumJoints; ++j) joints.push_back(row(s.joints.row(t).segment(3 * j, 3)));
    out["joints"] = joints;
    if (s.has_hand_pose()) {
      out["hand_orient"] = row(s.hand_orient.row(t));
      out["hand_pose"] = row(s.hand_pose.row(t));
      out["hand_transl"] = row(s.hand_transl.row(t));
      out["hand_betas"] = numbers(s.hand_betas.data(), s.hand_betas.size());
    }
    std::cout << out.dump() << '\n';
  }
  std::cout.flush();  // live: the consumer reads each frame as soon as it is final
}

void run(const StreamArgs& a) {
  const TriangleMesh mesh = TriangleMesh::load(a.mesh, parse_length_unit(a.unit));
  Checkpoint ckpt = load_checkpoint(a.model.empty() ? shipped_model("stream") : a.model);
  const HandModel hand = load_hand_or_default(a.hand, "right");
  SynthesisOptions o;
  o.fit = !a.no_fit;
  GEARS_CHECK(static_cast<int>(a.betas.size()) <= hand.num_betas(), "--betas has ", a.betas.size(),
              " values but the hand model has ", hand.num_betas(), " shape components");
  o.hand_betas =
      Eigen::Map<const Eigen::VectorXf>(a.betas.data(), static_cast<Eigen::Index>(a.betas.size()));
  StreamingSynthesizer synth(mesh, ckpt, hand, a.side, a.fps, o, a.lookahead);
  log_info("stream: reading frames from stdin; a frame is answered at most " +
           std::to_string(synth.latency_frames()) + " frames after it arrives");
  Vec3d object_pos = Vec3d::Zero(), object_orient = Vec3d::Zero();
  // The whole stream, for --record: the frames as they come out, the mesh by reference.
  Sequence recorded;
  recorded.fps = a.fps;
  recorded.side = a.side;
  recorded.obj_mesh = a.mesh;
  recorded.obj_mesh_unit = a.unit;
  auto answer = [&](const Sequence& frames, int first, int answered_at) {
    write_frames(frames, first, answered_at);
    if (!a.record.empty()) append_frames(recorded, frames);
  };
  std::string text;
  long number = 0;
  while (std::getline(std::cin, text)) {
    ++number;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const nlohmann::json line = parse_json(text, "stdin line " + std::to_string(number));
    GEARS_CHECK(line.is_object(), "stdin line ", number,
                ": not a JSON object; send one frame per line, e.g. {\"wrist_pos\": [x, y, z], "
                "\"wrist_orient\": [ax, ay, az], \"obj_transl\": [...], \"obj_orient\": [...]}");
    check_known_keys(line, {"wrist_pos", "wrist_orient", "obj_transl", "obj_orient"},
                     "stdin line " + std::to_string(number));
    GEARS_CHECK(line.contains("wrist_pos") && line.contains("wrist_orient"), "stdin line ", number,
                ": a frame needs 'wrist_pos' and 'wrist_orient'");
    const Vec3d wrist_pos = vec3(line, "wrist_pos", Vec3d::Zero(), number);
    const Vec3d wrist_orient = vec3(line, "wrist_orient", Vec3d::Zero(), number);
    object_pos = vec3(line, "obj_transl", object_pos, number);  // kept from the last frame
    object_orient = vec3(line, "obj_orient", object_orient, number);
    const int first = synth.frames_out();
    answer(synth.push(RigidTransform::from_axis_angle(wrist_orient, wrist_pos),
                      RigidTransform::from_axis_angle(object_orient, object_pos)),
           first, synth.frames_in() - 1);
  }
  const int first = synth.frames_out();
  answer(synth.finish(), first, -1);
  log_info("stream: " + std::to_string(synth.frames_out()) + " frames");
  if (!a.record.empty()) {
    recorded.obj_mesh = relative_mesh_path(a.mesh, a.record);
    write_sequence(a.record, recorded);
    log_info("stream: recorded the stream in " + a.record + " (gears export " + a.record +
             " -o OUT.glb to look at it)");
  }
}

void add_stream_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "stream",
      "Live synthesis over a pipe (VR, teleoperation): one frame per line on stdin as JSON "
      "({\"wrist_pos\": [x, y, z], \"wrist_orient\": [ax, ay, az], \"obj_transl\": [...], "
      "\"obj_orient\": [...]}, metres and axis-angle, z up; the object keys may be left out "
      "while it keeps still), one finished frame per line on stdout ({\"frame\", \"joints\" "
      "21x3, and hand_orient, hand_pose, hand_transl, hand_betas when fitting), each at most "
      "one window (30 frames) after its input, with the input frame that made it final "
      "(answered_at; null for the frames the end of input finishes); end of input ends the "
      "stream");
  static StreamArgs a;
  cmd->add_option("--mesh", a.mesh, "the object's mesh, in its own frame")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--unit", a.unit, "length unit of the mesh file: m, cm or mm")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->capture_default_str();
  cmd->add_option("--side", a.side, "the hand: right or left")
      ->check(CLI::IsMember({"right", "left"}))
      ->capture_default_str();
  cmd->add_option("--fps", a.fps, "frames per second of the stream")
      ->check(positive())
      ->capture_default_str();
  cmd->add_option("--model", a.model, "Checkpoint (default: the shipped model)");
  cmd->add_option("--hand", a.hand, "Hand model file (default: the open hand)");
  cmd->add_flag("--no-fit", a.no_fit, "Joints only: skip the hand fit of each finished chunk");
  cmd->add_option("--betas", a.betas,
                  "The hand's known shape (hand_betas, e.g. from a calibration), comma-separated; "
                  "default: the mean hand, its shape fitted on the first chunk")
      ->delimiter(',');
  cmd->add_option("--lookahead", a.lookahead,
                  "Future frames a window waits for, up to the trajectory features' reach (30 at "
                  "30 fps); -1: all of them, which makes the stream equal offline synthesis but "
                  "answers up to 59 frames late instead of 30 (tools/analysis/stream_lookahead.py "
                  "measured no loss of accuracy at 0)")
      ->check(CLI::Range(-1, 1000))
      ->capture_default_str();
  cmd->add_option("--record", a.record,
                  "Also write the whole stream, inputs and results, as a sequence npz when it "
                  "ends (for gears export)")
      ->check(output_file({".npz"}));
  cmd->callback([] { run(a); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "stream", add_stream_command);

}  // namespace gears::cli
