/// @file
/// @brief make-data: objects → grasps → sequences → sharded dataset (DESIGN §4), resume,
/// array-job shards and merging.
#include "gears/data/make_data.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "dataset_rng.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/paths.hpp"
#include "gears/core/progress.hpp"
#include "gears/data/dataset.hpp"
#include "gears/data/grasp_transfer.hpp"
#include "gears/data/mirror.hpp"
#include "gears/data/object_mesh.hpp"
#include "gears/hand/open_hand.hpp"
#include "gears/io/json.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/sequence_io.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gears {

namespace {

// Streams of derive_seed, so that every random choice has its own independent sequence.
enum : uint64_t {
  kStreamSize = 1,
  kStreamObjectSeed = 2,
  kStreamSplit = 4,
  kStreamGrasps = 5,
  kStreamSequence = 6,
  kStreamTransfer = 7,
};

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// One planned object: its manifest entry and where its mesh (and grasps) come from.
struct PlannedObject {
  DatasetObject meta;
  std::string file;  ///< mesh file (folder import) or static grasp file
  bool from_static = false;
  int transfer_of = -1;  ///< a resized copy (size_transfers): the plan index of its source
};

std::string shard_name(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%05d", k);
  return b;
}

std::string sanitize(const std::string& s) {
  std::string o;
  for (char c : s)
    o +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return o.empty() ? "object" : o;
}

/// Unique object names from relative mesh paths: the stem when unique, else the parent
/// folders (YCB's <name>/textured.obj), else the whole relative path.
std::vector<std::string> unique_names(const std::vector<fs::path>& rel) {
  std::map<std::string, int> stems;
  for (const fs::path& p : rel) ++stems[p.stem().string()];
  std::vector<std::string> out;
  std::set<std::string> used;
  for (const fs::path& p : rel) {
    std::string n = p.stem().string();
    if (stems[n] > 1) {
      const std::string parent = p.parent_path().generic_string();
      n = parent.empty() ? (p.parent_path() / p.stem()).generic_string() : parent;
    }
    std::replace(n.begin(), n.end(), '/', '-');
    n = sanitize(n);
    std::string u = n;
    for (int k = 2; used.count(u); ++k) u = n + "-" + std::to_string(k);
    used.insert(u);
    out.push_back(u);
  }
  return out;
}

/// The kinds procedural objects cycle through: `kinds`, else all. Throws naming an unknown
/// one and listing the valid names.
std::vector<ObjectKind> procedural_kinds(const MakeDataOptions& o) {
  if (o.kinds.empty()) return all_object_kinds();
  std::vector<ObjectKind> out;
  for (const std::string& k : o.kinds) {
    try {
      out.push_back(parse_object_kind(k));
    } catch (const Error& e) {
      GEARS_FAIL("make-data: --kinds: ", e.what());
    }
  }
  return out;
}

/// Appends o.size_transfers resized copies of every training object (after all the others,
/// so that the sources' seeds, and so their clips, do not change).
void add_resized_copies(const MakeDataOptions& o, std::vector<PlannedObject>& plan) {
  const int n = static_cast<int>(plan.size());
  const double lo = std::log(o.transfer_min_scale), hi = std::log(o.transfer_max_scale);
  for (int i = 0; i < n; ++i) {
    if (plan[static_cast<size_t>(i)].meta.split != "train") continue;
    for (int k = 0; k < o.size_transfers; ++k) {
      PlannedObject c;
      const DatasetObject& src = plan[static_cast<size_t>(i)].meta;
      detail::DataRng rng(
          detail::derive_seed(o.seed, kStreamTransfer, (static_cast<uint64_t>(i) << 8) | k));
      const double scale = std::round(std::exp(lo + (hi - lo) * rng.uniform()) * 1e4) / 1e4;
      c.transfer_of = i;
      c.meta.name = src.name + "-t" + std::to_string(k);
      c.meta.split = src.split;
      c.meta.source = "transfer";
      c.meta.kind = src.kind;
      c.meta.size = std::round(src.size * scale * 1e4) / 1e4;
      c.meta.transfer_of = src.name;
      c.meta.scale = scale;
      plan.push_back(c);
    }
  }
}

std::vector<PlannedObject> plan_objects(const MakeDataOptions& o) {
  std::vector<PlannedObject> plan;
  if (o.num_objects > 0) {
    const std::vector<ObjectKind> kinds = procedural_kinds(o);
    for (int i = 0; i < o.num_objects; ++i) {
      PlannedObject p;
      const ObjectKind kind = kinds[static_cast<size_t>(i) % kinds.size()];
      detail::DataRng rng(detail::derive_seed(o.seed, kStreamSize, static_cast<uint64_t>(i)));
      // Log-normal around 8 cm (σ_log 0.5: ±1σ is 5–13 cm), the range of hand-held objects.
      const double size = std::clamp(0.08 * std::exp(0.5 * rng.normal()), o.min_size, o.max_size);
      char name[64];
      std::snprintf(name, sizeof name, "%s-%05d", object_kind_name(kind).c_str(), i);
      p.meta.name = name;
      p.meta.kind = object_kind_name(kind);
      p.meta.size = std::round(size * 1e4) / 1e4;  // 0.1 mm: a size that prints exactly
      p.meta.seed = detail::derive_seed(o.seed, kStreamObjectSeed, static_cast<uint64_t>(i));
      p.meta.source = "procedural";
      plan.push_back(p);
    }
  } else if (!o.objects_dir.empty()) {
    GEARS_CHECK(fs::is_directory(o.objects_dir), "make-data: --objects ", o.objects_dir,
                " is neither a number nor a folder");
    std::vector<fs::path> rel;
    for (const auto& e : fs::recursive_directory_iterator(o.objects_dir))
      if (e.is_regular_file() && is_mesh_file(e.path().string()))
        rel.push_back(fs::relative(e.path(), o.objects_dir));
    std::sort(rel.begin(), rel.end());
    GEARS_CHECK(!rel.empty(), "make-data: no mesh files (.obj .ply .stl .off .gltf .glb) in ",
                o.objects_dir);
    const std::vector<std::string> names = unique_names(rel);
    for (size_t i = 0; i < rel.size(); ++i) {
      PlannedObject p;
      p.meta.name = names[i];
      p.file = (fs::path(o.objects_dir) / rel[i]).string();
      p.meta.source = rel[i].generic_string();
      plan.push_back(p);
    }
  } else {
    std::set<std::string> used;
    for (const std::string& f : o.static_grasps) {
      const StaticGraspFile sg = read_static_grasps(f);
      PlannedObject p;
      std::string n =
          sanitize(sg.object.empty() ? fs::path(sg.obj_mesh).stem().string() : sg.object);
      std::string u = n;
      for (int k = 2; used.count(u); ++k) u = n + "-" + std::to_string(k);
      used.insert(u);
      p.meta.name = u;
      p.file = f;
      p.from_static = true;
      p.meta.source = fs::path(f).filename().string();
      plan.push_back(p);
    }
  }
  // Splits by object: a seeded shuffle, then test, val, the rest train.
  const int n = static_cast<int>(plan.size());
  std::vector<int> order(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<size_t>(i)] = i;
  detail::DataRng rng(detail::derive_seed(o.seed, kStreamSplit, 0));
  for (int i = n - 1; i > 0; --i)
    std::swap(order[static_cast<size_t>(i)], order[rng.below(static_cast<uint64_t>(i) + 1)]);
  auto count = [&](double f) {
    if (n < 3 || f <= 0) return 0;
    return std::max(1, static_cast<int>(std::lround(f * n)));
  };
  const int n_test = count(o.test_fraction), n_val = count(o.val_fraction);
  for (int r = 0; r < n; ++r) {
    PlannedObject& p = plan[static_cast<size_t>(order[static_cast<size_t>(r)])];
    p.meta.split = r < n_test ? "test" : r < n_test + n_val ? "val" : "train";
  }
  add_resized_copies(o, plan);
  std::set<std::string> names;
  for (PlannedObject& p : plan) {
    GEARS_CHECK(names.insert(p.meta.name).second, "make-data: two objects are named '", p.meta.name,
                "' (a resized copy is named <object>-t<k>); rename the mesh file");
    p.meta.mesh = "objects/" + p.meta.name + ".obj";
    if (o.left_hands) p.meta.mesh_mirrored = "objects/" + p.meta.name + ".mirror.obj";
  }
  return plan;
}

json sequence_options_json(const SequenceSynthesisOptions& s) {
  return {{"fps", s.fps},
          {"approach_frames", s.approach_frames},
          {"carry_frames", s.carry_frames},
          {"reach_speed", s.reach_speed},
          {"pose_noise", s.pose_noise},
          {"orient_noise", s.orient_noise},
          {"ease", s.ease},
          {"max_intersection_volume", s.max_intersection_volume},
          {"voxel_pitch", s.voxel_pitch},
          {"min_start_distance", s.min_start_distance},
          {"table_check", s.table_check},
          {"table_tolerance", s.table_tolerance},
          {"place_radius", s.place_radius},
          {"lift_min", s.lift_min},
          {"lift_max", s.lift_max},
          {"max_tilt", s.max_tilt},
          {"max_shift", s.max_shift},
          {"max_yaw", s.max_yaw}};
}

json grasp_options_json(const GraspSynthesisOptions& g) {
  return {{"batch_size", g.batch_size},
          {"max_batches", g.max_batches},
          {"stage1_steps", g.stage1_steps},
          {"stage2_steps", g.stage2_steps},
          {"precision_fraction", g.precision_fraction},
          {"preshape_jitter", g.preshape_jitter},
          {"four_finger_extent", g.four_finger_extent},
          {"betas_std", g.betas_std},
          {"sdf_pitch", g.sdf_pitch},
          {"sample_vertices", g.sample_vertices},
          {"dedup_distance", g.dedup_distance},
          {"min_approach_z", g.min_approach_z},
          {"support_plane", g.support_plane},
          {"support_margin", g.support_margin},
          {"support_clearance", g.support_clearance},
          {"start_clearance", g.start_clearance}};
}

json object_json(const DatasetObject& o) {
  json j = {{"name", o.name}, {"split", o.split}, {"mesh", o.mesh}, {"source", o.source}};
  if (!o.mesh_mirrored.empty()) j["mesh_mirrored"] = o.mesh_mirrored;
  if (!o.kind.empty()) {
    j["kind"] = o.kind;
    j["size"] = o.size;
    if (o.transfer_of.empty()) j["seed"] = o.seed;
  }
  if (!o.transfer_of.empty()) {
    j["transfer_of"] = o.transfer_of;
    j["scale"] = o.scale;
  }
  return j;
}

struct Run {
  const MakeDataOptions& o;
  std::string hand_source;
  HandModel right, left;
  std::vector<PlannedObject> plan;
  std::vector<std::vector<int>> shards;  ///< object indices per shard
  json manifest;
};

/// Whether the run makes the object: every object, or with only_splits those of these splits.
bool is_made(const MakeDataOptions& o, const PlannedObject& p) {
  return o.only_splits.empty() ||
         std::find(o.only_splits.begin(), o.only_splits.end(), p.meta.split) != o.only_splits.end();
}

json make_manifest(const Run& r) {
  const MakeDataOptions& o = r.o;
  json settings = {{"grasps_per_object", o.grasps_per_object},
                   {"sequences_per_grasp", o.sequences_per_grasp},
                   {"left_hands", o.left_hands},
                   {"hand", r.hand_source},
                   {"objects_per_shard", o.objects_per_shard},
                   {"val_fraction", o.val_fraction},
                   {"test_fraction", o.test_fraction},
                   {"sequence", sequence_options_json(o.sequence)},
                   {"grasp", grasp_options_json(o.grasp)},
                   {"grasp_source", o.grasp_source ? "custom" : "synthesize_grasps"}};
  if (o.size_transfers > 0)
    settings["size_transfers"] = {{"copies", o.size_transfers},
                                  {"min_scale", o.transfer_min_scale},
                                  {"max_scale", o.transfer_max_scale}};
  if (o.num_objects > 0) {
    json kinds = json::array();
    for (ObjectKind k : procedural_kinds(o)) kinds.push_back(object_kind_name(k));
    settings["objects"] = {{"procedural", o.num_objects},
                           {"kinds", kinds},
                           {"min_size", o.min_size},
                           {"max_size", o.max_size},
                           {"resolution", o.object_resolution}};
  } else if (!o.objects_dir.empty()) {
    settings["objects"] = {{"folder", o.objects_dir}, {"unit", metres_per_unit(o.unit)}};
  } else {
    settings["objects"] = {{"static_grasps", o.static_grasps}};
  }
  if (!o.only_splits.empty()) settings["only_splits"] = o.only_splits;
  json m = {{"format", "gears-dataset"},
            {"format_version", kDatasetFormatVersion},
            {"generator", {{"tool", "gears make-data"}, {"seed", o.seed}, {"settings", settings}}},
            {"hand", {{"right", "hand/right.npz"}, {"left", o.left_hands ? "hand/left.npz" : ""}}},
            {"complete", false}};
  json objects = json::array();
  for (const PlannedObject& p : r.plan)
    if (is_made(o, p)) objects.push_back(object_json(p.meta));
  m["objects"] = objects;
  json splits = json::object();
  for (const std::string& s : dataset_splits()) {
    json names = json::array();
    for (const PlannedObject& p : r.plan)
      if (p.meta.split == s && is_made(o, p)) names.push_back(p.meta.name);
    splits[s] = names;
  }
  m["splits"] = splits;
  json shards = json::array();
  for (size_t k = 0; k < r.shards.size(); ++k) {
    json names = json::array();
    for (int i : r.shards[k]) names.push_back(r.plan[static_cast<size_t>(i)].meta.name);
    shards.push_back({{"name", shard_name(static_cast<int>(k))}, {"objects", names}});
  }
  m["shards"] = shards;
  return m;
}

HandModel load_right_hand(const MakeDataOptions& o, std::string& source) {
  HandModel h;
  if (!o.hand.empty()) {
    h = HandModel::load(o.hand);
    source = fs::path(o.hand).filename().string();
  } else {
    const fs::path asset = fs::path(assets_dir()) / "hands" / "open_right.npz";
    if (fs::exists(asset)) {
      h = HandModel::load(asset.string());
      source = "assets/hands/open_right.npz";
    } else {
      h = make_open_hand();
      source = "open hand (generated)";
    }
  }
  GEARS_CHECK(h.side == "right",
              "make-data: --hand must be a right hand (left hands are made by "
              "mirroring), got side '",
              h.side, "'");
  return h;
}

/// Removes leftovers of a killed writer ("*.tmp-<pid>") in a folder.
void remove_temp_files(const fs::path& dir) {
  if (!fs::is_directory(dir)) return;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(e.path());
}

TriangleMesh load_object_mesh(const Run& r, const PlannedObject& p, StaticGraspFile* sg) {
  if (p.meta.source == "procedural") {
    const ObjectKind kind = parse_object_kind(p.meta.kind);
    return make_procedural_object(kind, p.meta.size, p.meta.seed, r.o.object_resolution).mesh;
  }
  if (p.from_static) {
    *sg = read_static_grasps(p.file);
    const std::string mesh = (fs::path(p.file).parent_path() / sg->obj_mesh).string();
    // The grasp file's own unit (gears grasp --unit writes it), else make-data's --unit.
    const LengthUnit unit =
        sg->obj_mesh_unit.empty() ? r.o.unit : parse_length_unit(sg->obj_mesh_unit);
    const MeshData md = read_mesh(mesh, unit);
    return TriangleMesh(md.vertices, md.faces);
  }
  const MeshData md = read_mesh(p.file, r.o.unit);
  return TriangleMesh(md.vertices, md.faces);
}

std::vector<double> percentiles(std::vector<double> v) {
  if (v.empty()) return {0, 0, 0, 0};
  std::sort(v.begin(), v.end());
  double s = 0;
  for (double x : v) s += x;
  auto q = [&](double f) { return v[static_cast<size_t>(f * static_cast<double>(v.size() - 1))]; };
  return {s / static_cast<double>(v.size()), q(0.5), q(0.95), v.back()};
}

json stats_json(const std::vector<double>& v) {
  const std::vector<double> p = percentiles(v);
  auto r6 = [](double x) { return std::round(x * 1e6) / 1e6; };
  return {{"mean", r6(p[0])}, {"median", r6(p[1])}, {"p95", r6(p[2])}, {"max", r6(p[3])}};
}

/// The summary of every complete shard in `dir` (from their index.json files only, so it is
/// the same however the run was split or interrupted).
json summarize_shards(const std::string& dir, const json& manifest) {
  json per_split = {{"train", 0}, {"val", 0}, {"test", 0}};
  json rejected = json::object();
  int64_t grasps = 0, candidates = 0, attempted = 0, accepted = 0;
  std::vector<double> pd, iv, fingers;
  for (const json& s : manifest["shards"]) {
    const fs::path ix = fs::path(dir) / "shards" / s["name"].get<std::string>() / "index.json";
    if (!fs::exists(ix)) continue;
    const json j = load_json(ix.string());
    grasps += j.value("grasps", 0);
    candidates += j.value("grasp_candidates", 0);
    attempted += j.value("attempted", 0);
    accepted += j.value("accepted", 0);
    for (const auto& [k, v] : j["rejected"].items())
      rejected[k] = rejected.value(k, 0) + v.get<int>();
    for (const json& q : j["grasp_quality"]) {
      pd.push_back(q["penetration_depth"].get<double>() * 1e3);
      iv.push_back(q["intersection_volume"].get<double>() * 1e6);
      fingers.push_back(q["fingers"].get<double>());
    }
    for (const json& e : j["sequences"]) {
      const std::string sp = e["split"].get<std::string>();
      per_split[sp] = per_split[sp].get<int>() + 1;
    }
  }
  return {{"sequences", per_split},
          {"grasps", grasps},
          {"grasp_candidates", candidates},
          {"attempted", attempted},
          {"accepted", accepted},
          {"rejected", rejected},
          {"grasp_quality",
           {{"penetration_depth_mm", stats_json(pd)},
            {"intersection_volume_cm3", stats_json(iv)},
            {"fingers_in_contact", stats_json(fingers)}}}};
}

bool all_shards_complete(const std::string& dir, const json& manifest) {
  for (const json& s : manifest["shards"])
    if (!fs::exists(fs::path(dir) / "shards" / s["name"].get<std::string>() / "index.json"))
      return false;
  return true;
}

void finish_manifest(const std::string& dir, json manifest) {
  manifest["complete"] = true;
  manifest["summary"] = summarize_shards(dir, manifest);
  save_json((fs::path(dir) / "dataset.json").string(), manifest);
}

/// Grasp synthesis settings of a run: o.grasp with its count, and the reach distance its
/// sequences start from (which must clear the table too).
GraspSynthesisOptions grasp_options(const MakeDataOptions& o) {
  GraspSynthesisOptions go = o.grasp;
  go.count = o.grasps_per_object;
  go.reach_distance = static_cast<float>((o.sequence.approach_frames - 1) * o.sequence.reach_speed /
                                         o.sequence.fps);
  return go;
}

/// Makes one shard: meshes of its objects, grasps, sequences, then index.json.
void make_shard(Run& r, int k, MakeDataSummary& sum, ProgressBar* bar) {
  const MakeDataOptions& o = r.o;
  const fs::path out(o.output);
  const fs::path dir = out / "shards" / shard_name(k);
  fs::remove_all(dir);  // an incomplete shard is redone from scratch
  fs::create_directories(dir);
  json entries = json::array(), quality = json::array(), rejected = json::object();
  int grasps_total = 0, candidates = 0, attempted = 0, accepted = 0;
  // The training objects' meshes and grasps, for their resized copies later in the shard.
  std::map<int, std::pair<TriangleMesh, std::vector<StaticGrasp>>> sources;
  for (int oi : r.shards[static_cast<size_t>(k)]) {
    const PlannedObject& p = r.plan[static_cast<size_t>(oi)];
    const std::string& name = p.meta.name;
    StaticGraspFile sg;
    TriangleMesh mesh;
    std::vector<StaticGrasp> grasps;
    auto t0 = Clock::now();
    if (p.transfer_of >= 0) {
      const auto& [from_mesh, from_grasps] = sources.at(p.transfer_of);
      GraspSynthesisStats gs;
      GraspTransfer t = transfer_grasps(
          r.right, from_grasps, from_mesh, static_cast<float>(p.meta.scale), name, grasp_options(o),
          detail::derive_seed(o.seed, kStreamGrasps, static_cast<uint64_t>(oi)), &gs);
      mesh = std::move(t.object);
      grasps = std::move(t.grasps);
      candidates += gs.tried;
    } else if (p.from_static) {
      mesh = load_object_mesh(r, p, &sg);
      grasps = sg.grasps;
      if (!grasps.empty() && grasps.front().side == "left") {
        // A left grasp of O is a right grasp of O mirrored: keep gears' right-hand pipeline.
        mesh = mirror_mesh(mesh);
        for (StaticGrasp& g : grasps) g = mirror_grasp(g, r.left, r.right);
      }
      if (o.grasps_per_object > 0 && static_cast<int>(grasps.size()) > o.grasps_per_object)
        grasps.resize(static_cast<size_t>(o.grasps_per_object));
      for (StaticGrasp& g : grasps) g.object = name;
    } else {
      mesh = load_object_mesh(r, p, &sg);
      GraspSynthesisStats gs;
      const uint64_t gseed = detail::derive_seed(o.seed, kStreamGrasps, static_cast<uint64_t>(oi));
      if (o.grasp_source)
        grasps = o.grasp_source(r.right, mesh, name, o.grasps_per_object, gseed, &gs);
      else
        grasps = synthesize_grasps(r.right, mesh, name, grasp_options(o), gseed, {}, &gs);
      candidates += gs.tried;
    }
    if (o.size_transfers > 0 && p.transfer_of < 0 && p.meta.split == "train")
      sources[oi] = {mesh, grasps};
    sum.grasp_seconds += since(t0);
    t0 = Clock::now();
    write_mesh((out / p.meta.mesh).string(), mesh.vertices, mesh.faces);
    if (o.left_hands) {
      const TriangleMesh mm = mirror_mesh(mesh);
      write_mesh((out / p.meta.mesh_mirrored).string(), mm.vertices, mm.faces);
    }
    grasps_total += static_cast<int>(grasps.size());
    const SequenceSynthesizer synth(r.right, mesh, o.sequence);
    for (size_t g = 0; g < grasps.size(); ++g) {
      const StaticGrasp& grasp = grasps[g];
      quality.push_back({{"object", name},
                         {"grasp", g},
                         {"penetration_depth", grasp.penetration_depth},
                         {"intersection_volume", grasp.intersection_volume},
                         {"fingers", grasp.num_contact_fingers()},
                         {"type", grasp.type}});
      for (int s = 0; s < o.sequences_per_grasp; ++s) {
        const uint64_t sseed = detail::derive_seed(
            o.seed, kStreamSequence,
            (static_cast<uint64_t>(oi) << 32) | (g << 8) | static_cast<uint64_t>(s));
        char stem[256];
        std::snprintf(stem, sizeof stem, "%s_g%03d_s%d", name.c_str(), static_cast<int>(g), s);
        const std::string rel_mesh = "../../" + p.meta.mesh;
        SynthesizedSequence res = synth.synthesize(grasp, rel_mesh, sseed);
        ++attempted;
        if (!res.accepted()) {
          const std::string why = sequence_reject_name(res.reject);
          rejected[why] = rejected.value(why, 0) + 1;
          continue;
        }
        ++accepted;
        json e = {{"object", name},
                  {"split", p.meta.split},
                  {"frames", res.sequence.num_frames()},
                  {"grasp", g},
                  {"grasp_frame", res.grasp_frame},
                  {"grasp_penetration", grasp.penetration_depth},
                  {"grasp_volume", grasp.intersection_volume},
                  {"grasp_fingers", grasp.num_contact_fingers()},
                  {"max_intersection", res.max_intersection_volume}};
        const std::string rfile = "shards/" + shard_name(k) + "/" + stem + "_right.npz";
        write_sequence((out / rfile).string(), res.sequence);
        e["file"] = rfile;
        e["side"] = "right";
        entries.push_back(e);
        if (o.left_hands) {
          const Sequence left =
              mirror_sequence(res.sequence, r.right, r.left, "../../" + p.meta.mesh_mirrored);
          const std::string lfile = "shards/" + shard_name(k) + "/" + stem + "_left.npz";
          write_sequence((out / lfile).string(), left);
          e["file"] = lfile;
          e["side"] = "left";
          entries.push_back(e);
        }
        sum.sequences_per_split[p.meta.split] += o.left_hands ? 2 : 1;
      }
    }
    sum.sequence_seconds += since(t0);
    ++sum.objects;
    if (bar) {
      bar->tick(std::max<int64_t>(1, o.grasps_per_object));
      std::ostringstream pf;
      const int tried = sum.grasp_candidates + candidates;
      if (tried > 0)
        pf << "grasps " << std::lround(100.0 * (sum.grasps + grasps_total) / tried) << "% ";
      const int att = sum.attempted + attempted;
      if (att > 0)
        pf << "sequences " << std::lround(100.0 * (sum.accepted + accepted) / att) << "% accepted";
      bar->set_postfix(pf.str());
    }
  }
  json ix = {{"format_version", kDatasetFormatVersion},
             {"shard", k},
             {"grasps", grasps_total},
             {"grasp_candidates", candidates},
             {"attempted", attempted},
             {"accepted", accepted},
             {"rejected", rejected},
             {"grasp_quality", quality},
             {"sequences", entries}};
  json objects = json::array();
  for (int oi : r.shards[static_cast<size_t>(k)])
    objects.push_back(r.plan[static_cast<size_t>(oi)].meta.name);
  ix["objects"] = objects;
  save_json((dir / "index.json").string(), ix);  // last: marks the shard complete
  sum.grasps += grasps_total;
  sum.grasp_candidates += candidates;
  sum.attempted += attempted;
  sum.accepted += accepted;
  for (const auto& [key, v] : rejected.items()) sum.rejected[key] += v.get<int>();
  ++sum.shards_made;
}

}  // namespace

GraspSynthesisOptions MakeDataOptions::default_grasp_options() {
  GraspSynthesisOptions g;
  g.betas_std = 1.0f;
  return g;
}

void MakeDataOptions::validate() const {
  GEARS_CHECK(!output.empty(), "make-data: give an output folder (-o DIR)");
  const int sources = (num_objects > 0) + !objects_dir.empty() + !static_grasps.empty();
  GEARS_CHECK(sources == 1,
              "make-data: give exactly one object source: --objects N, --objects "
              "DIR or --static-grasps FILE");
  GEARS_CHECK(num_objects >= 0, "make-data: --objects must be positive");
  GEARS_CHECK(grasps_per_object >= 0 && (grasps_per_object > 0 || !static_grasps.empty()),
              "make-data: --grasps-per-object must be at least 1, got ", grasps_per_object);
  GEARS_CHECK(sequences_per_grasp >= 1, "make-data: sequences per grasp must be at least 1");
  GEARS_CHECK(objects_per_shard >= 1, "make-data: objects per shard must be at least 1");
  GEARS_CHECK(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count,
              "make-data: --shard i/N needs 0 ≤ i < N, got ", shard_index, "/", shard_count);
  GEARS_CHECK(min_size > 0 && max_size >= min_size, "make-data: need 0 < min_size ≤ max_size");
  GEARS_CHECK(val_fraction >= 0 && test_fraction >= 0 && val_fraction + test_fraction < 1,
              "make-data: split fractions must be ≥ 0 and sum below 1");
  for (const std::string& s : only_splits)
    GEARS_CHECK(
        std::find(dataset_splits().begin(), dataset_splits().end(), s) != dataset_splits().end(),
        "make-data: --splits: '", s, "' is not a split (train, val, test)");
  GEARS_CHECK(object_resolution >= 8, "make-data: object resolution must be at least 8");
  GEARS_CHECK(kinds.empty() || num_objects > 0,
              "make-data: --kinds selects procedural objects; give --objects N");
  (void)procedural_kinds(*this);
  GEARS_CHECK(grasp.betas_std >= 0, "make-data: --betas-std must be ≥ 0, got ", grasp.betas_std);
  GEARS_CHECK(grasp.sdf_pitch >= 0, "make-data: --sdf-pitch must be ≥ 0 m (0: automatic), got ",
              grasp.sdf_pitch);
  GEARS_CHECK(size_transfers >= 0 && size_transfers < 256,
              "make-data: --size-transfers must be in [0, 255], got ", size_transfers);
  GEARS_CHECK(transfer_min_scale > 0 && transfer_max_scale >= transfer_min_scale,
              "make-data: --transfer-scale needs 0 < min ≤ max, got ", transfer_min_scale, ",",
              transfer_max_scale);
  sequence.validate();
}

std::string MakeDataSummary::text() const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1);
  o << "make-data: " << objects << " objects in " << shards_made << " shards";
  if (shards_skipped > 0) o << " (" << shards_skipped << " shards already complete)";
  o << ", " << format_duration(seconds) << "\n";
  o << "  grasps      " << grasps;
  if (grasp_candidates > 0)
    o << " accepted of " << grasp_candidates << " candidates (" << 100.0 * grasps / grasp_candidates
      << "%)";
  if (grasp_seconds > 0) o << ", " << 60.0 * grasps / grasp_seconds << " per minute";
  o << "\n  sequences   " << accepted << " of " << attempted << " accepted";
  if (attempted > 0) o << " (" << 100.0 * accepted / attempted << "%)";
  if (sequence_seconds > 0) o << ", " << 60.0 * attempted / sequence_seconds << " per minute";
  o << "\n";
  if (!rejected.empty()) {
    o << "  rejected   ";
    for (const auto& [k, v] : rejected) o << " " << k << " " << v;
    o << "\n";
  }
  o << "  files       ";
  for (const std::string& s : dataset_splits()) {
    auto it = sequences_per_split.find(s);
    o << s << " " << (it == sequences_per_split.end() ? 0 : it->second) << "  ";
  }
  o << "\n";
  return o.str();
}

MakeDataSummary make_data(const MakeDataOptions& options) {
  options.validate();
  const auto t_start = Clock::now();
  Run r{options, {}, {}, {}, {}, {}, {}};
  r.right = load_right_hand(options, r.hand_source);
  r.left = r.right.mirrored();
  r.plan = plan_objects(options);
  // Shards of objects_per_shard objects, each with its resized copies (a copy needs its
  // source's grasps).
  int n = 0;
  while (n < static_cast<int>(r.plan.size()) && r.plan[static_cast<size_t>(n)].transfer_of < 0) ++n;
  std::vector<int> shard_of(static_cast<size_t>(n));
  for (int i = 0; i < n; i += options.objects_per_shard) {
    std::vector<int> ids;
    for (int j = i; j < std::min(n, i + options.objects_per_shard); ++j) {
      ids.push_back(j);
      shard_of[static_cast<size_t>(j)] = static_cast<int>(r.shards.size());
    }
    r.shards.push_back(ids);
  }
  for (int j = n; j < static_cast<int>(r.plan.size()); ++j)
    r.shards[static_cast<size_t>(
                 shard_of[static_cast<size_t>(r.plan[static_cast<size_t>(j)].transfer_of)])]
        .push_back(j);
  // only_splits: the other objects leave their shards, which keep their names and the made
  // objects their seeds (by plan index), so those clips are a full run's.
  for (std::vector<int>& ids : r.shards)
    ids.erase(
        std::remove_if(ids.begin(), ids.end(),
                       [&](int i) { return !is_made(options, r.plan[static_cast<size_t>(i)]); }),
        ids.end());
  r.manifest = make_manifest(r);
  if (options.shard_count > 1)
    r.manifest["job"] = {{"index", options.shard_index}, {"count", options.shard_count}};

  const fs::path out(options.output);
  const fs::path manifest_path = out / "dataset.json";
  if (fs::exists(manifest_path)) {
    GEARS_CHECK(options.resume, options.output,
                ": already holds a dataset; pass --resume to finish it, or choose a new folder");
    const json old = load_json(manifest_path.string());
    GEARS_CHECK(old.value("generator", json()) == r.manifest["generator"] &&
                    old.value("objects", json()) == r.manifest["objects"] &&
                    old.value("job", json()) == r.manifest.value("job", json()),
                options.output,
                ": --resume with other settings than the run that made it (dataset.json "
                "'generator' or '--shard' differ); use the same options or a new folder");
  } else {
    GEARS_CHECK(!fs::exists(out) || fs::is_empty(out) || options.resume, options.output,
                ": exists and is not empty; give a new or empty folder");
  }
  fs::create_directories(out / "objects");
  fs::create_directories(out / "hand");
  fs::create_directories(out / "shards");
  remove_temp_files(out);
  remove_temp_files(out / "objects");
  remove_temp_files(out / "hand");
  r.right.save((out / "hand" / "right.npz").string());
  if (options.left_hands) r.left.save((out / "hand" / "left.npz").string());
  save_json(manifest_path.string(), r.manifest);

  MakeDataSummary sum;
  std::vector<int> todo;
  int64_t total = 0;
  for (int k = 0; k < static_cast<int>(r.shards.size()); ++k) {
    if (k % options.shard_count != options.shard_index) continue;
    if (fs::exists(out / "shards" / shard_name(k) / "index.json")) {
      ++sum.shards_skipped;
      continue;
    }
    todo.push_back(k);
    total += static_cast<int64_t>(r.shards[static_cast<size_t>(k)].size()) *
             std::max(1, options.grasps_per_object);
  }
  {
    std::unique_ptr<ProgressBar> bar;
    if (options.progress) bar = std::make_unique<ProgressBar>(total, "make-data", "grasps");
    for (int k : todo) {
      make_shard(r, k, sum, bar.get());
      if (options.after_shard) options.after_shard(k);
    }
  }
  if (options.shard_count == 1 && all_shards_complete(options.output, r.manifest))
    finish_manifest(options.output, r.manifest);
  sum.seconds = since(t_start);
  return sum;
}

void merge_datasets(const std::string& output, const std::vector<std::string>& parts) {
  GEARS_CHECK(!parts.empty(), "make-data --merge: give the folders of the shard jobs");
  json base;
  std::vector<json> manifests;
  for (const std::string& p : parts) {
    const fs::path m = fs::path(p) / "dataset.json";
    GEARS_CHECK(fs::exists(m), p, ": not a dataset folder (no dataset.json)");
    json j = load_json(m.string());
    j.erase("job");
    j.erase("summary");
    j["complete"] = false;
    if (base.is_null()) base = j;
    GEARS_CHECK(j == base, p, ": made with other settings than ", parts.front(),
                " (dataset.json differs); merge only the jobs of one run");
    manifests.push_back(j);
  }
  const fs::path out(output);
  GEARS_CHECK(!fs::exists(out / "dataset.json"), output,
              ": already holds a dataset; merge into a new folder");
  fs::create_directories(out / "shards");
  fs::create_directories(out / "objects");
  fs::create_directories(out / "hand");
  const auto copy = [](const fs::path& from, const fs::path& to) {
    fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  };
  // Hand files are the same in every part.
  for (const auto& e : fs::directory_iterator(fs::path(parts.front()) / "hand"))
    if (e.path().filename().string().find(".tmp-") == std::string::npos)
      copy(e.path(), out / "hand" / e.path().filename());
  for (const json& s : base["shards"]) {
    const std::string name = s["name"].get<std::string>();
    std::string from;
    for (const std::string& p : parts)
      if (fs::exists(fs::path(p) / "shards" / name / "index.json")) {
        from = p;
        break;
      }
    GEARS_CHECK(!from.empty(), "make-data --merge: shard ", name,
                " is complete in none of the parts; rerun its job (with --resume)");
    fs::create_directories(out / "shards" / name);
    for (const auto& e : fs::directory_iterator(fs::path(from) / "shards" / name))
      copy(e.path(), out / "shards" / name / e.path().filename());
    for (const json& on : s["objects"]) {
      for (const json& ob : base["objects"]) {
        if (ob["name"] != on) continue;
        for (const char* key : {"mesh", "mesh_mirrored"}) {
          if (!ob.contains(key)) continue;
          const std::string rel = ob[key].get<std::string>();
          copy(fs::path(from) / rel, out / rel);
        }
      }
    }
  }
  finish_manifest(output, base);
}

StaticGraspFile read_static_grasps(const std::string& path) {
  const Npz z = Npz::load(path);
  StaticGraspFile f;
  GEARS_CHECK(z.has("obj_mesh"), path,
              ": key 'obj_mesh' is missing (the object's mesh path, relative to this file)");
  f.obj_mesh = z.str("obj_mesh");
  if (z.has("obj_mesh_unit")) {
    f.obj_mesh_unit = z.str("obj_mesh_unit");
    GEARS_CHECK(is_mesh_unit(f.obj_mesh_unit), path,
                ": key 'obj_mesh_unit' must be 'm', 'cm' or 'mm', got '", f.obj_mesh_unit, "'");
  }
  if (z.has("object")) f.object = z.str("object");
  const std::string side = z.has("side") ? z.str("side") : "right";
  GEARS_CHECK(side == "right" || side == "left", path, ": key 'side' must be right or left");
  const MatrixXfR orient = z.matrix("orient", -1, 3);
  const int64_t n = orient.rows();
  const MatrixXfR pose = z.matrix("pose", n, 45);
  const MatrixXfR transl = z.matrix("transl", n, 3);
  MatrixXfR betas;
  if (z.shape("betas").size() == 1) {
    const Eigen::VectorXf b = z.vector("betas");
    betas = b.transpose().replicate(n, 1);
  } else {
    betas = z.matrix("betas", n, -1);
  }
  auto opt_vec = [&](const char* key) {
    return z.has(key) ? Eigen::VectorXf(z.vector(key, n)) : Eigen::VectorXf::Zero(n);
  };
  const Eigen::VectorXf pd = opt_vec("penetration_depth"), iv = opt_vec("intersection_volume"),
                        st = opt_vec("stability");
  const Eigen::VectorXi cf = z.has("contact_fingers")
                                 ? Eigen::VectorXi(z.ivector("contact_fingers", n))
                                 : Eigen::VectorXi::Zero(n);
  std::vector<std::string> types;
  if (z.has("type")) types = z.array("type").strings();
  for (int64_t i = 0; i < n; ++i) {
    StaticGrasp g;
    g.object = f.object;
    g.side = side;
    g.betas = betas.row(i).transpose();
    g.orient = orient.row(i).transpose();
    g.pose = pose.row(i).transpose();
    g.transl = transl.row(i).transpose();
    g.penetration_depth = pd[i];
    g.intersection_volume = iv[i];
    g.contact_fingers = static_cast<uint8_t>(cf[i]);
    g.stability = st[i];
    if (static_cast<size_t>(i) < types.size()) g.type = types[static_cast<size_t>(i)];
    f.grasps.push_back(std::move(g));
  }
  return f;
}

void write_static_grasps(const std::string& path, const StaticGraspFile& f) {
  const int64_t n = static_cast<int64_t>(f.grasps.size());
  GEARS_CHECK(n > 0, path, ": no grasps to write");
  const int S = static_cast<int>(f.grasps.front().betas.size());
  const std::string side = f.grasps.front().side;
  MatrixXfR betas(n, S), orient(n, 3), pose(n, 45), transl(n, 3);
  Eigen::VectorXf pd(n), iv(n), st(n);
  Eigen::VectorXi cf(n);
  std::vector<std::string> types;
  for (int64_t i = 0; i < n; ++i) {
    const StaticGrasp& g = f.grasps[static_cast<size_t>(i)];
    GEARS_CHECK(g.side == side && g.betas.size() == S && g.pose.size() == 45, path, ": grasp ", i,
                " differs in side, number of betas or pose size from grasp 0");
    betas.row(i) = g.betas.transpose();
    orient.row(i) = g.orient.transpose();
    pose.row(i) = g.pose.transpose();
    transl.row(i) = g.transl.transpose();
    pd[i] = g.penetration_depth;
    iv[i] = g.intersection_volume;
    st[i] = g.stability;
    cf[i] = g.contact_fingers;
    types.push_back(g.type);
  }
  Npz z;
  z.set("betas", betas);
  z.set("orient", orient);
  z.set("pose", pose);
  z.set("transl", transl);
  z.set_string("obj_mesh", f.obj_mesh);
  if (!f.obj_mesh_unit.empty()) z.set_string("obj_mesh_unit", f.obj_mesh_unit);
  if (!f.object.empty()) z.set_string("object", f.object);
  z.set_string("side", side);
  z.set("penetration_depth", pd);
  z.set("intersection_volume", iv);
  z.set_int("contact_fingers", cf);
  z.set("stability", st);
  z.set("type", NpyArray::make_strings(types, {n}));
  z.save(path);
}

}  // namespace gears
