/// @file
/// @brief Dataset loader (DESIGN §4) and its human summary.
#include "gears/data/dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/format.hpp"
#include "gears/core/log.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/io/json.hpp"
#include "gears/io/sequence_io.hpp"

namespace fs = std::filesystem;

namespace gears {

const std::vector<std::string>& dataset_splits() {
  static const std::vector<std::string> s = {"train", "val", "test"};
  return s;
}

Dataset Dataset::open(const std::string& dir) {
  Dataset d;
  d.m_dir = fs::absolute(fs::path(dir)).lexically_normal().string();
  const std::string manifest = (fs::path(d.m_dir) / "dataset.json").string();
  GEARS_CHECK(!fs::is_regular_file(dir), dir,
              ": is a file; a dataset is a folder that `gears make-data -o DIR` made");
  GEARS_CHECK(fs::exists(manifest), dir,
              ": not a dataset (no dataset.json); make one with `gears make-data -o ", dir, "`");
  const nlohmann::json j = load_json(manifest);
  GEARS_CHECK(get_or<std::string>(j, "format", "", manifest) == "gears-dataset", manifest,
              ": key 'format' must be \"gears-dataset\"");
  d.m_version = get_required<int>(j, "format_version", manifest);
  GEARS_CHECK(d.m_version == kDatasetFormatVersion, manifest, ": format_version ", d.m_version,
              " is not supported (this gears reads version ", kDatasetFormatVersion,
              "); regenerate the dataset");
  d.m_seed = get_or<uint64_t>(j, "generator.seed", 0, manifest);
  d.m_complete = get_or<bool>(j, "complete", false, manifest);
  d.m_right_hand = get_or<std::string>(j, "hand.right", "", manifest);
  d.m_left_hand = get_or<std::string>(j, "hand.left", "", manifest);

  const nlohmann::json objects = get_required<nlohmann::json>(j, "objects", manifest);
  GEARS_CHECK(objects.is_array(), manifest, ": key 'objects' must be a list");
  for (size_t i = 0; i < objects.size(); ++i) {
    const nlohmann::json& o = objects[i];
    const std::string w = manifest + " objects[" + std::to_string(i) + "]";
    DatasetObject obj;
    obj.name = get_required<std::string>(o, "name", w);
    obj.split = get_required<std::string>(o, "split", w);
    obj.mesh = get_required<std::string>(o, "mesh", w);
    obj.mesh_mirrored = get_or<std::string>(o, "mesh_mirrored", "", w);
    obj.source = get_or<std::string>(o, "source", "", w);
    obj.kind = get_or<std::string>(o, "kind", "", w);
    obj.size = get_or<double>(o, "size", 0.0, w);
    obj.seed = get_or<uint64_t>(o, "seed", 0, w);
    obj.transfer_of = get_or<std::string>(o, "transfer_of", "", w);
    obj.scale = get_or<double>(o, "scale", 0.0, w);
    const auto& sp = dataset_splits();
    GEARS_CHECK(std::find(sp.begin(), sp.end(), obj.split) != sp.end(), w, ": split '", obj.split,
                "' is not train, val or test");
    d.m_objects.push_back(std::move(obj));
  }

  const nlohmann::json shards = get_required<nlohmann::json>(j, "shards", manifest);
  GEARS_CHECK(shards.is_array(), manifest, ": key 'shards' must be a list");
  d.m_num_shards = static_cast<int>(shards.size());
  int missing = 0;
  for (size_t k = 0; k < shards.size(); ++k) {
    const std::string name = get_required<std::string>(
        shards[k], "name", manifest + " shards[" + std::to_string(k) + "]");
    const std::string index = (fs::path(d.m_dir) / "shards" / name / "index.json").string();
    if (!fs::exists(index)) {
      ++missing;
      continue;
    }
    ++d.m_complete_shards;
    const nlohmann::json ix = load_json(index);
    const nlohmann::json seqs = get_required<nlohmann::json>(ix, "sequences", index);
    GEARS_CHECK(seqs.is_array(), index, ": key 'sequences' must be a list");
    for (size_t i = 0; i < seqs.size(); ++i) {
      const nlohmann::json& s = seqs[i];
      const std::string w = index + " sequences[" + std::to_string(i) + "]";
      DatasetEntry e;
      e.file = get_required<std::string>(s, "file", w);
      e.object = get_required<std::string>(s, "object", w);
      e.split = get_required<std::string>(s, "split", w);
      e.side = get_required<std::string>(s, "side", w);
      e.frames = get_required<int>(s, "frames", w);
      e.shard = static_cast<int>(k);
      e.grasp = get_or<int>(s, "grasp", -1, w);
      e.grasp_frame = get_or<int>(s, "grasp_frame", -1, w);
      e.grasp_penetration = get_or<double>(s, "grasp_penetration", 0.0, w);
      e.grasp_volume = get_or<double>(s, "grasp_volume", 0.0, w);
      e.grasp_fingers = get_or<int>(s, "grasp_fingers", 0, w);
      e.max_intersection = get_or<double>(s, "max_intersection", 0.0, w);
      d.m_entries.push_back(std::move(e));
    }
  }
  if (missing > 0)
    log_warn(dir + ": " + std::to_string(missing) + " of " + std::to_string(d.m_num_shards) +
             " shards are incomplete (no index.json) and are skipped; finish them with "
             "`gears make-data --resume`");
  return d;
}

const DatasetObject& Dataset::object(const std::string& name) const {
  for (const DatasetObject& o : m_objects)
    if (o.name == name) return o;
  GEARS_FAIL(m_dir, ": no object called '", name, "' in dataset.json");
}

const DatasetEntry& Dataset::entry(int i) const {
  GEARS_CHECK(i >= 0 && i < size(), m_dir, ": sequence ", i, " out of range [0, ", size(), ")");
  return m_entries[static_cast<size_t>(i)];
}

std::vector<int> Dataset::sequences(const std::string& split) const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i)
    if (split == "all" || m_entries[static_cast<size_t>(i)].split == split) out.push_back(i);
  return out;
}

std::string Dataset::path(int i) const {
  return (fs::path(m_dir) / entry(i).file).string();
}

Sequence Dataset::read(int i) const {
  return read_sequence(path(i));
}

std::string Dataset::mesh_path(int i) const {
  const std::string p = path(i);
  return resolve_obj_mesh(p, read_sequence(p));
}

std::vector<SequenceWindow> Dataset::windows(const std::vector<int>& seqs, int length,
                                             int stride) const {
  GEARS_CHECK(length > 0 && stride > 0, "dataset windows: length and stride must be positive, got ",
              length, " and ", stride);
  std::vector<SequenceWindow> out;
  for (int i : seqs)
    for (int s = 0; s + length <= entry(i).frames; s += stride) out.push_back({i, s});
  return out;
}

namespace {

/// "mean 0.41, median 0.30, p95 1.20" of a list.
std::string distribution(std::vector<double> v, int prec) {
  if (v.empty()) return "-";
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  auto q = [&](double p) { return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))]; };
  return "mean " + fixed(sum / static_cast<double>(v.size()), prec) + ", median " +
         fixed(q(0.5), prec) + ", p95 " + fixed(q(0.95), prec) + ", max " + fixed(v.back(), prec);
}

}  // namespace

std::string describe_dataset(const std::string& dir) {
  const Dataset d = Dataset::open(dir);
  const nlohmann::json j = load_json((fs::path(d.dir()) / "dataset.json").string());
  std::ostringstream o;
  o << "dataset " << d.dir() << "\n";
  o << "  format        gears-dataset v" << d.format_version() << "\n";
  o << "  generator     " << j.value("generator", nlohmann::json::object()).value("tool", "?")
    << ", seed " << d.seed() << "\n";
  o << "  shards        " << d.num_complete_shards() << " of " << d.num_shards() << " complete"
    << (d.complete() ? "" : " (run not finished)") << "\n";
  if (!d.right_hand().empty())
    o << "  hand          " << d.right_hand() << (d.left_hand().empty() ? "" : ", " + d.left_hand())
      << "\n";
  std::map<std::string, int> obj_count;
  for (const DatasetObject& ob : d.objects()) ++obj_count[ob.split];
  o << "  split         objects  sequences (right/left)  frames  windows 30/15\n";
  for (const std::string& sp : dataset_splits()) {
    const std::vector<int> seqs = d.sequences(sp);
    int right = 0;
    long frames = 0;
    for (int i : seqs) {
      right += d.entry(i).side == "right";
      frames += d.entry(i).frames;
    }
    o << "  " << std::left << std::setw(14) << sp << std::right << std::setw(7) << obj_count[sp]
      << std::setw(11) << seqs.size() << " (" << right << "/" << seqs.size() - right << ")"
      << std::setw(10) << frames << std::setw(10) << d.windows(seqs).size() << "\n";
  }
  std::vector<double> pd, iv, fingers, reach;
  for (const DatasetEntry& e : d.entries()) {
    if (e.grasp < 0 || e.side != "right") continue;  // a left clip repeats its right twin
    pd.push_back(e.grasp_penetration * 1e3);
    iv.push_back(e.grasp_volume * 1e6);
    fingers.push_back(e.grasp_fingers);
    reach.push_back(e.max_intersection * 1e6);
  }
  if (!pd.empty()) {
    o << "  grasp PD mm   " << distribution(pd, 2) << "\n";
    o << "  grasp IV cm3  " << distribution(iv, 3) << "\n";
    o << "  fingers       " << distribution(fingers, 2) << "\n";
    o << "  reach IV cm3  " << distribution(reach, 3) << "\n";
  }
  if (j.contains("summary") && j["summary"].contains("rejected") &&
      !j["summary"]["rejected"].empty()) {
    o << "  rejected      ";
    bool first = true;
    for (const auto& [k, v] : j["summary"]["rejected"].items()) {
      o << (first ? "" : ", ") << k << " " << v.dump();
      first = false;
    }
    o << "\n";
  }
  return o.str();
}

HandModel dataset_right_hand(const Dataset& dataset, const std::string& fallback) {
  if (!dataset.right_hand().empty()) {
    HandModel h = HandModel::load((fs::path(dataset.dir()) / dataset.right_hand()).string());
    return h.side == "right" ? h : h.mirrored();
  }
  return load_hand_or_default(fallback, "right");
}

}  // namespace gears
