/// @file
/// @brief Summaries of npz/npy/mesh/JSON files for `gears info`.
#include "gears/io/file_info.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/paths.hpp"
#include "gears/io/json.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/npz.hpp"
#include "gltf_document.hpp"
#include "zip_archive.hpp"

namespace gears {

namespace {

std::string megabytes(std::uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", static_cast<double>(bytes) / 1e6);
  return buf;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// The value column: shown for scalars, short strings and tiny arrays only.
std::string short_value(const NpyArray& a) {
  if (a.dtype == DType::kUnicode) {
    if (a.size() != 1) return "";
    const std::string s = a.strings()[0];
    return s.size() <= 60 ? "'" + s + "'" : "";
  }
  if (a.size() == 0 || a.size() > 4) return "";
  std::string out = a.ndim() == 0 ? "" : "[";
  for (int64_t i = 0; i < a.size(); ++i) {
    if (i) out += ", ";
    out += a.dtype == DType::kBool ? (a.value(i) != 0 ? "True" : "False") : number(a.value(i));
  }
  return out + (a.ndim() == 0 ? "" : "]");
}

void array_line(std::ostringstream& out, const std::string& key, const NpyArray& a, size_t width) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), "  %-*s  %-8s  %-14s", static_cast<int>(width), key.c_str(),
                dtype_name(a.dtype, a.itemsize).c_str(), shape_str(a.shape).c_str());
  std::string line = buf;
  const std::string v = short_value(a);
  if (!v.empty()) line += "  " + v;
  while (!line.empty() && line.back() == ' ') line.pop_back();
  out << line << '\n';
}

/// "  key  value" lines of a JSON object's leaves, nested keys joined by dots.
void leaf_lines(std::ostringstream& out, const nlohmann::json& j, const std::string& prefix) {
  for (const auto& item : j.items()) {
    const std::string key = prefix.empty() ? item.key() : prefix + "." + item.key();
    if (item.value().is_object() && !item.value().empty()) {
      leaf_lines(out, item.value(), key);
    } else {
      out << "  " << key << "  " << item.value().dump() << '\n';
    }
  }
}

/// The JSON object an archive entry holds, or null when it holds none.
nlohmann::json json_object_in(const std::string& bytes) {
  if (bytes.empty() || bytes.front() != '{') return nullptr;
  nlohmann::json j = nlohmann::json::parse(bytes, nullptr, /*allow_exceptions=*/false);
  return j.is_object() ? j : nullptr;
}

}  // namespace

FileKind file_kind(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".npz") return FileKind::kNpz;
  if (ext == ".npy") return FileKind::kNpy;
  if (ext == ".json") return FileKind::kJson;
  if (ext == ".ckpt") return FileKind::kCheckpoint;
  return is_mesh_file(path) ? FileKind::kMesh : FileKind::kUnknown;
}

std::string describe_npz(const std::string& path) {
  const Npz z = Npz::load(path);
  std::ostringstream out;
  const std::vector<std::string> keys = z.keys();
  out << path << ": npz archive, " << keys.size() << (keys.size() == 1 ? " key" : " keys") << '\n';
  size_t width = 4;
  for (const std::string& k : keys) width = std::max(width, k.size());
  for (const std::string& k : keys) {
    const std::string why = z.unsupported_reason(k);
    if (!why.empty()) {
      out << "  " << k << std::string(width - k.size(), ' ') << "  not readable: " << why << '\n';
      continue;
    }
    array_line(out, k, z.array(k), width);
  }
  return out.str();
}

std::string describe_npy(const std::string& path) {
  const NpyArray a = load_npy(path);
  std::ostringstream out;
  out << path << ": npy array\n";
  array_line(out, "data", a, 4);
  return out.str();
}

double surface_area(const Points& vertices, const Faces& faces) {
  double area = 0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Vec3d a = vertices.row(faces(f, 0)).cast<double>();
    const Vec3d b = vertices.row(faces(f, 1)).cast<double>();
    const Vec3d c = vertices.row(faces(f, 2)).cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

std::string describe_mesh(const std::string& path, const MeshData& m) {
  std::ostringstream out;
  const Eigen::RowVector3f lo = m.vertices.colwise().minCoeff();
  const Eigen::RowVector3f hi = m.vertices.colwise().maxCoeff();
  const Eigen::RowVector3f ext = hi - lo;
  out << path << ": triangle mesh\n"
      << "  vertices  " << m.vertices.rows() << '\n'
      << "  faces     " << m.faces.rows() << '\n'
      << "  extent    " << number(ext.x()) << " x " << number(ext.y()) << " x " << number(ext.z())
      << " m\n"
      << "  bounds    [" << number(lo.x()) << ", " << number(lo.y()) << ", " << number(lo.z())
      << "] to [" << number(hi.x()) << ", " << number(hi.y()) << ", " << number(hi.z()) << "]\n"
      << "  area      " << number(surface_area(m.vertices, m.faces)) << " m^2\n";
  for (const std::string& w : m.warnings) out << "  warning   " << w << '\n';
  return out.str();
}

std::string describe_json(const std::string& path) {
  const nlohmann::json j = load_json(path);
  std::ostringstream out;
  if (!j.is_object()) {
    out << path << ": JSON " << j.type_name() << '\n';
    return out.str();
  }
  out << path << ": JSON object, " << j.size() << (j.size() == 1 ? " key" : " keys") << '\n';
  for (const auto& item : j.items()) {
    const nlohmann::json& v = item.value();
    out << "  " << item.key() << "  " << v.type_name();
    if (v.is_array() || v.is_object()) {
      out << " of " << v.size();
    } else {
      const std::string s = v.dump();
      if (s.size() <= 60) out << "  " << s;
    }
    out << '\n';
  }
  return out.str();
}

namespace {

/// The vertex count of a node's mesh (its first primitive's POSITION), or 0.
long mesh_vertices(const nlohmann::json& doc, const nlohmann::json& node) {
  if (!node.contains("mesh")) return 0;
  const auto& prim = doc["meshes"][node["mesh"].get<size_t>()]["primitives"][0];
  return doc["accessors"][prim["attributes"]["POSITION"].get<size_t>()]["count"].get<long>();
}

/// The scene's extras.gears of a gears export, or null.
const nlohmann::json* gears_extras(const nlohmann::json& doc) {
  const auto scenes = doc.find("scenes");
  if (scenes == doc.end() || !scenes->is_array() || scenes->empty()) return nullptr;
  const nlohmann::json& s = (*scenes)[0];
  if (!s.contains("extras") || !s["extras"].contains("gears")) return nullptr;
  return &s["extras"]["gears"];
}

}  // namespace

int gears_glb_frames(const std::string& path) {
  const nlohmann::json doc = gltf::read_document(path, /*with_buffers=*/false).json;
  const nlohmann::json* g = gears_extras(doc);
  return g ? g->value("num_frames", 0) : -1;
}

std::string describe_gears_glb(const std::string& path) {
  if (lower_extension(path) != ".glb") return "";
  const nlohmann::json doc = gltf::read_document(path, /*with_buffers=*/false).json;
  const nlohmann::json* extras = gears_extras(doc);
  if (!extras) return "";
  const nlohmann::json& g = *extras;
  const int T = g.value("num_frames", 0);
  const double fps = g.value("fps", 30.0);
  std::ostringstream out;
  out << path << ": gears animation (binary glTF, " << megabytes(std::filesystem::file_size(path))
      << " MB), " << T << " frames at " << number(fps) << " fps ("
      << number(T > 0 ? (T - 1) / fps : 0.0) << " s)\n";
  const nlohmann::json nodes = doc.value("nodes", nlohmann::json::array());
  for (const auto& node : nodes) {
    if (!node.contains("extras") || !node["extras"].contains("gears")) continue;
    const nlohmann::json& e = node["extras"]["gears"];
    const std::string role = e.value("role", ""), name = e.value("name", "");
    if (role == "object") {
      out << "  object   " << name << ": " << mesh_vertices(doc, node) << " vertices"
          << (e.contains("contact") ? ", contact per frame" : "") << "\n";
    } else if (role == "hand" && e.value("rig", false)) {
      const auto& skin = doc["skins"][node["skin"].get<size_t>()];
      out << "  hand     " << name << ": a rig of " << skin["joints"].size() << " joints, "
          << e.value("num_vertices", 0) << " vertices\n";
    } else if (role == "hand") {
      out << "  hand     " << name << ": " << e.value("num_vertices", 0)
          << " vertices, a morph target per frame\n";
    } else if (role == "markers") {
      out << "  markers  " << name << ": " << e.value("count", 0) << " points\n";
    }
  }
  const nlohmann::json figures = g.value("figures", nlohmann::json::object());
  for (const auto& [figure, values] : figures.items()) {
    double top = -1e300;
    int at = -1;
    for (size_t k = 0; k < values.size(); ++k)
      if (values[k].is_number() && values[k].get<double>() > top)
        top = values[k].get<double>(), at = static_cast<int>(k);
    out << "  figure   " << figure;
    if (at >= 0) out << ": largest " << number(top) << " at frame " << at;
    out << "\n";
  }
  return out.str();
}

std::string describe_checkpoint(const std::string& path) {
  // A torch archive (torch::serialize::OutputArchive): the pickled record data.pkl names the
  // entries (checkpoint.hpp's keys) and every tensor's bytes are an entry <root>/data/<n>. The
  // config and the metadata are the two tensors that hold JSON objects; only the config has
  // "sensors". What is read here is the bytes, so LibTorch need not load.
  const ZipReader zip(path, "a gears checkpoint");
  nlohmann::json config, meta;
  bool tagged = false;
  std::uint64_t tensor_bytes = 0;
  size_t tensors = 0;
  for (size_t i = 0; i < zip.entries().size(); ++i) {
    const ZipReader::Entry& e = zip.entries()[i];
    const std::string name = e.name.substr(e.name.find('/') + 1);
    if (name == "data.pkl") {
      tagged = zip.read(i).find("gears_checkpoint_format") != std::string::npos;
    } else if (name.rfind("data/", 0) == 0) {
      ++tensors;
      tensor_bytes += e.size;
      if (e.size > (1u << 20)) continue;  // weights, not JSON
      nlohmann::json j = json_object_in(zip.read(i));
      if (j.is_null()) continue;
      (j.contains("sensors") ? config : meta) = std::move(j);
    }
  }
  GEARS_CHECK(tagged && config.is_object(), path,
              ": is not a gears checkpoint (write one with gears train or save_checkpoint)");
  std::ostringstream out;
  out << path << ": gears checkpoint, config '" << config.value("name", std::string("?")) << "', "
      << tensors << " tensors, " << megabytes(tensor_bytes) << " MB\n";
  if (meta.is_object()) {
    out << "training:\n";
    leaf_lines(out, meta, "");
  }
  out << "config:\n";
  leaf_lines(out, config, "");
  return out.str();
}

}  // namespace gears
