/// @file
/// @brief `gears bench [TASK]`: how fast synthesis runs on this machine. Every case synthesizes
/// the benchmark scene (synth/bench_scene.hpp) or the user's task and is reported as a ratio
/// against the baseline, the shipped model with the paper's fit, measured in the same command.
#include <ATen/Parallel.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/progress.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/io/json.hpp"
#include "gears/synth/bench_scene.hpp"
#include "gears/synth/streaming.hpp"
#include "gears/synth/synthesize.hpp"

namespace gears::cli {

namespace {

struct BenchArgs {
  std::string task, mesh, unit, model, hand, json;
  std::vector<std::string> cases{"synthesis", "penetration", "world-fit", "paper-size",
                                 "streaming"};
  int frames = 120, repeat = 3, threads = 0;
};

/// One case's runs: seconds per stage (synthesis) or per pushed frame (streaming).
struct CaseResult {
  std::string name, description;
  std::vector<SynthesisTimings> runs;
  int latency_frames = -1;  ///< streaming only
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One figure of every run of a case: a member (&SynthesisTimings::fitting) or a function.
template <class Figure>
std::vector<double> per_run(const CaseResult& r, Figure figure) {
  std::vector<double> v;
  for (const SynthesisTimings& t : r.runs) v.push_back(std::invoke(figure, t));
  return v;
}

/// The process's peak resident memory so far (getrusage; Linux counts ru_maxrss in KiB).
double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

/// The scene's surfaces, mesh query and penetration field: what synthesize spent outside the
/// stages it times.
double scene_seconds(const SynthesisTimings& t) {
  return t.total - t.sensors - t.networks - t.ik_and_local - t.fitting;
}

SynthesisTimings run_synthesis(const Sequence& task, const TriangleMesh& mesh, Checkpoint& model,
                               const HandModel& hand, const SynthesisOptions& options) {
  SynthesisTimings t;
  synthesize(task, mesh, model, hand, options, &t);
  return t;
}

/// Streaming: the clip pushed frame by frame; `total` is the wall time of all pushes and finish.
SynthesisTimings run_streaming(const Sequence& task, const TriangleMesh& mesh, Checkpoint& model,
                               const HandModel& hand, int& latency) {
  const auto t0 = std::chrono::steady_clock::now();
  StreamingSynthesizer s(mesh, model, hand, task.side, task.fps);
  const Trajectory wrist = task.wrist_trajectory(), object = task.object_trajectory();
  for (int t = 0; t < task.num_frames(); ++t) s.push(wrist.poses[t], object.poses[t]);
  s.finish();
  latency = s.latency_frames();
  SynthesisTimings out;
  out.total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

const std::vector<std::pair<std::string, std::string>>& known_cases() {
  static const std::vector<std::pair<std::string, std::string>> cases{
      {"synthesis", "the model, the default fit (baseline)"},
      {"penetration", "the model, fitting with the penetration term (--penetration-weight 1)"},
      {"world-fit", "the model, the fit smoothing in the world as Eq. 14 (--fit-world-frame)"},
      {"paper-size", "untrained networks at the paper's sizes, the paper's fit"},
      {"streaming", "the model, streamed frame by frame (StreamingSynthesizer)"}};
  return cases;
}

std::string describe(const std::string& name) {
  for (const auto& [n, d] : known_cases())
    if (n == name) return d;
  std::string names;
  for (const auto& c : known_cases()) names += (names.empty() ? "" : ", ") + c.first;
  GEARS_FAIL("bench: unknown case '", name, "' in --cases; the cases are ", names);
}

nlohmann::json case_json(const CaseResult& r, double baseline, int frames, double fps) {
  const std::vector<double> totals = per_run(r, &SynthesisTimings::total);
  const double total = median(totals);
  nlohmann::json j = {{"case", r.name},
                      {"description", r.description},
                      {"runs", r.runs.size()},
                      {"total_ms", 1e3 * total},
                      {"min_ms", 1e3 * *std::min_element(totals.begin(), totals.end())},
                      {"vs_baseline", baseline > 0 ? total / baseline : 0.0},
                      {"real_time_factor", frames / fps / total}};
  if (r.latency_frames >= 0) {
    j["ms_per_frame"] = 1e3 * total / frames;
    j["frame_budget_fraction"] = total / frames * fps;
    j["latency_frames"] = r.latency_frames;
  } else {
    j["sensors_ms"] = 1e3 * median(per_run(r, &SynthesisTimings::sensors));
    j["networks_ms"] = 1e3 * median(per_run(r, &SynthesisTimings::networks));
    j["ik_and_local_ms"] = 1e3 * median(per_run(r, &SynthesisTimings::ik_and_local));
    j["fitting_ms"] = 1e3 * median(per_run(r, &SynthesisTimings::fitting));
    j["scene_ms"] = 1e3 * median(per_run(r, scene_seconds));
  }
  return j;
}

void print_table(const nlohmann::json& report) {
  std::printf(
      "| case | total (ms) | fastest (ms) | vs baseline | x real time | sensors | networks "
      "| IK + local | fitting | scene |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const nlohmann::json& c : report["cases"]) {
    std::printf("| %s | %.0f | %.0f | %.2fx | %.1f |", c["case"].get<std::string>().c_str(),
                c["total_ms"].get<double>(), c["min_ms"].get<double>(),
                c["vs_baseline"].get<double>(), c["real_time_factor"].get<double>());
    if (c.contains("ms_per_frame")) {
      std::printf(" %.1f ms per frame, look-ahead %d frames | | | | |\n",
                  c["ms_per_frame"].get<double>(), c["latency_frames"].get<int>());
      continue;
    }
    for (const char* k : {"sensors_ms", "networks_ms", "ik_and_local_ms", "fitting_ms", "scene_ms"})
      std::printf(" %.0f |", c[k].get<double>());
    std::printf("\n");
  }
  std::printf("\nCases:\n");
  for (const nlohmann::json& c : report["cases"])
    std::printf("- %s: %s\n", c["case"].get<std::string>().c_str(),
                c["description"].get<std::string>().c_str());
}

void run(const BenchArgs& a) {
  std::vector<CaseResult> results;
  for (const std::string& c : a.cases) results.push_back({c, describe(c), {}, -1});
  if (a.threads > 0) at::set_num_threads(a.threads);

  const std::string model_file = a.model.empty() ? shipped_model("bench") : a.model;
  Checkpoint model = load_checkpoint(model_file);
  Checkpoint paper_size;
  const HandModel hand = load_hand_or_default(a.hand, "right");
  // The scene: the user's task when given, else the benchmark mug.
  Sequence task = a.task.empty() ? mug_reach_and_carry(a.frames) : read_task(a.task);
  const TriangleMesh mesh =
      a.task.empty() ? bench_mug() : task_object(a.task, task, a.mesh, a.unit);
  const int frames = task.num_frames();

  // One untimed run per case first: caches, lazy initialisation and page faults.
  ProgressBar bar(static_cast<int64_t>(results.size()) * (a.repeat + 1), "bench", "runs");
  for (CaseResult& r : results) {
    std::function<SynthesisTimings()> once;
    if (r.name == "streaming") {
      once = [&] { return run_streaming(task, mesh, model, hand, r.latency_frames); };
    } else if (r.name == "paper-size") {
      if (!paper_size.model) {
        paper_size.model = GearsModel(paper_size.config);  // ModelConfig's defaults: the paper's
        paper_size.model->eval();
      }
      once = [&] { return run_synthesis(task, mesh, paper_size, hand, {}); };
    } else {
      SynthesisOptions o;
      if (r.name == "penetration") o.fitting.w_penetration = 1.0f;
      if (r.name == "world-fit") o.fitting.temporal_in_wrist_frame = false;
      once = [&, o] { return run_synthesis(task, mesh, model, hand, o); };
    }
    for (int i = 0; i <= a.repeat; ++i) {
      const SynthesisTimings t = once();
      if (i > 0) r.runs.push_back(t);
      bar.tick();
    }
  }
  bar.finish();

  double baseline = 0;
  for (const CaseResult& r : results)
    if (r.name == "synthesis") baseline = median(per_run(r, &SynthesisTimings::total));
  nlohmann::json report = {{"model", model_file},
                           {"task", a.task.empty() ? "the benchmark mug" : a.task},
                           {"frames", frames},
                           {"fps", task.fps},
                           {"repeat", a.repeat},
                           {"torch_threads", at::get_num_threads()},
                           {"cases", nlohmann::json::array()}};
  for (const CaseResult& r : results)
    report["cases"].push_back(case_json(r, baseline, frames, task.fps));
  report["peak_rss_mb"] = peak_rss_mb();

  const std::string scene =
      a.task.empty() ? "a 10 cm mug reached for, lifted and turned" : "the task " + a.task;
  std::printf(
      "gears bench: %d frames (%.1f s at %.0f fps) of %s; median of %d runs after one "
      "warm-up; LibTorch threads: %d; model %s\n\n",
      frames, frames / task.fps, task.fps, scene.c_str(), a.repeat, at::get_num_threads(),
      model_file.c_str());
  print_table(report);
  if (baseline <= 0)
    std::printf("\n(no 'synthesis' case ran, so there is no baseline: vs baseline reads 0)\n");
  std::printf("\nPeak memory of the whole command: %.0f MB\n", report["peak_rss_mb"].get<double>());
  std::fflush(stdout);  // the table before the log line on stderr
  if (!a.json.empty()) {
    save_json(a.json, report);
    log_info("wrote " + a.json);
  }
}

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bench", "Time synthesis on this machine (stages, penetration term, streaming), as ratios");
  static BenchArgs a;
  auto* task = cmd->add_option("TASK", a.task,
                               "Time this task (sequence .npz or .json, as for synthesize) instead "
                               "of the benchmark mug");
  cmd->add_option("--mesh", a.mesh, "The task's object mesh (default: the task's obj_mesh)")
      ->needs(task);
  cmd->add_option("--unit", a.unit,
                  "Length unit of the task's mesh file: m, cm or mm (default: the task's "
                  "obj_mesh_unit, else m)")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->needs(task);
  cmd->add_option("--model", a.model, "Checkpoint (default: the shipped model)");
  cmd->add_option("--hand", a.hand, "Hand model file (default: the open hand)");
  std::string cases_help = "Cases to run, the baseline 'synthesis' first:";
  for (const auto& [name, what] : known_cases()) cases_help += " " + name + " (" + what + ");";
  cases_help.back() = '.';
  cmd->add_option("--cases", a.cases, cases_help)->delimiter(',')->capture_default_str();
  cmd->add_option("--frames", a.frames, "Frames of the benchmark mug scene (at 30 fps)")
      ->check(CLI::Range(2, 100000))
      ->excludes(task)
      ->capture_default_str();
  cmd->add_option("--repeat", a.repeat, "Timed runs per case (after one warm-up run)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--threads", a.threads, "LibTorch threads (0: LibTorch's default)")
      ->check(non_negative())
      ->capture_default_str();
  cmd->add_option("--json", a.json, "Also write the figures as JSON to this file");
  cmd->callback([] { run(a); });
}

GEARS_REGISTER_COMMAND("", "bench", add_bench_command);

}  // namespace

}  // namespace gears::cli
