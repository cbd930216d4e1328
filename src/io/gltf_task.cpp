/// @file
/// @brief A synthesis task from an animated glTF scene.
#include "gears/io/gltf_task.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/log.hpp"
#include "gears/core/paths.hpp"
#include "gears/core/rotation.hpp"
#include "gltf_document.hpp"

namespace gears {

namespace {

using Mat4d = Eigen::Matrix4d;

/// glTF's world is y up, gears' z up: (x, y, z) ↦ (x, −z, y), the inverse of the root rotation
/// that write_glb puts above everything it exports.
Mat4d y_up_to_z_up() {
  Mat4d C = Mat4d::Identity();
  C.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return C;
}

constexpr int kFloat = 5126, kByte = 5120, kUnsignedByte = 5121, kShort = 5122,
              kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kTriangles = 4;

/// Bytes per component of a glTF component type, or 0.
int component_size(int type) {
  switch (type) {
    case kByte:
    case kUnsignedByte:
      return 1;
    case kShort:
    case kUnsignedShort:
      return 2;
    case kFloat:
    case kUnsignedInt:
      return 4;
    default:
      return 0;
  }
}

/// One component of an accessor's element as a double, as glTF defines normalised integers.
double component(const std::uint8_t* p, int type, bool normalized) {
  switch (type) {
    case kFloat: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case kByte: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case kUnsignedByte:
      return normalized ? *p / 255.0 : *p;
    case kShort: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case kUnsignedShort: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    default: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

int components_of(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT4") return 16;
  return 0;
}

/// `j[key]`, or an empty array where `j` has no such key: a view into the document, not a copy
/// (json::value copies its default and its result).
const nlohmann::json& member(const nlohmann::json& j, const char* key) {
  static const nlohmann::json kNone = nlohmann::json::array();
  const auto it = j.find(key);
  return it == j.end() ? kNone : *it;
}

std::vector<double> numbers(const nlohmann::json& node, const char* key,
                            std::vector<double> fallback) {
  if (!node.contains(key)) return fallback;
  return node[key].get<std::vector<double>>();
}

/// The glTF file and what the task is read from.
class GltfScene {
 public:
  explicit GltfScene(const std::string& path) : m_path(path) {
    const std::string ext = lower_extension(path);
    GEARS_CHECK(ext == ".glb" || ext == ".gltf", path,
                ": not a glTF scene; gears reads .glb and .gltf files");
    m_doc = gltf::read_document(path);
    m_nodes = &member(m_doc.json, "nodes");
    m_parent.assign(nodes().size(), -1);
    for (size_t n = 0; n < nodes().size(); ++n)
      for (int c : nodes()[n].value("children", std::vector<int>{})) {
        GEARS_CHECK(c >= 0 && size_t(c) < nodes().size(), path, ": node ", n, " has child ", c,
                    ", which does not exist");
        m_parent[size_t(c)] = int(n);
      }
    const nlohmann::json& animations = member(m_doc.json, "animations");
    if (!animations.empty()) {
      if (animations.size() > 1)
        log_warn(path + ": " + std::to_string(animations.size()) +
                 " animations; the task is read from the first, '" +
                 animations[0].value("name", std::string()) + "'");
      read_channels(animations[0]);
    }
  }

  GltfScene(const GltfScene&) = delete;  // m_nodes points into m_doc
  GltfScene& operator=(const GltfScene&) = delete;

  const nlohmann::json& json() const { return m_doc.json; }
  const nlohmann::json& nodes() const { return *m_nodes; }
  std::string node_name(int n) const { return nodes()[size_t(n)].value("name", std::string()); }
  const std::string& path() const { return m_path; }
  bool animated() const { return !m_channels.empty(); }
  double first_key() const { return m_first; }
  double last_key() const { return m_last; }

  /// Every element of accessor `index` as doubles, `components` each; `what` names it.
  std::vector<double> read_accessor(int index, int components, const std::string& what) const {
    const nlohmann::json& accessors = member(m_doc.json, "accessors");
    GEARS_CHECK(index >= 0 && size_t(index) < accessors.size(), m_path, ": ", what,
                " refers to accessor ", index, ", which does not exist");
    const nlohmann::json& a = accessors[size_t(index)];
    const std::string where = m_path + ": accessor " + std::to_string(index) + " (" + what + ")";
    GEARS_CHECK(!a.contains("sparse"), where, " is sparse, which gears does not read");
    const int have = components_of(a.value("type", std::string()));
    GEARS_CHECK(have == components, where, " has ", have, " components per element, not ",
                components);
    const int type = a.value("componentType", 0), size = component_size(type);
    GEARS_CHECK(size > 0, where, " has an unknown component type ", type);
    const size_t count = a.value("count", size_t(0));
    std::vector<double> out(count * size_t(components), 0.0);
    if (!a.contains("bufferView")) return out;  // glTF: all zeros
    const nlohmann::json& views = member(m_doc.json, "bufferViews");
    const size_t v = a["bufferView"];
    GEARS_CHECK(v < views.size(), where, " refers to buffer view ", v, ", which does not exist");
    const nlohmann::json& view = views[v];
    const size_t b = view.value("buffer", size_t(0));
    GEARS_CHECK(b < m_doc.buffers.size(), where, " reads buffer ", b, ", which does not exist");
    const std::vector<std::uint8_t>& buffer = m_doc.buffers[b];
    const size_t element = size_t(size * components);
    const size_t stride = view.value("byteStride", element);
    const size_t start = view.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
    const size_t end = std::min(
        buffer.size(), view.value("byteOffset", size_t(0)) + view.value("byteLength", size_t(0)));
    GEARS_CHECK(count == 0 || start + (count - 1) * stride + element <= end, where,
                " reaches past the end of its buffer view; the file is damaged");
    const bool normalized = a.value("normalized", false);
    for (size_t e = 0; e < count; ++e)
      for (int c = 0; c < components; ++c)
        out[e * size_t(components) + size_t(c)] =
            component(buffer.data() + start + e * stride + size_t(c * size), type, normalized);
    return out;
  }

  /// Node n's world transform (glTF's y-up world) at time t.
  Mat4d world(int n, double t) const {
    Mat4d M = local(n, t);
    for (int p = m_parent[size_t(n)]; p >= 0; p = m_parent[size_t(p)]) M = local(p, t) * M;
    return M;
  }

 private:
  struct Channel {
    std::string path;  ///< translation, rotation or scale
    std::string interpolation;
    std::vector<double> times;
    std::vector<double> values;  ///< CUBICSPLINE: in-tangent, value, out-tangent per key
    int components = 3;
  };

  void read_channels(const nlohmann::json& anim) {
    const nlohmann::json& channels = member(anim, "channels");
    const nlohmann::json& samplers = member(anim, "samplers");
    for (size_t i = 0; i < channels.size(); ++i) {
      const nlohmann::json target = channels[i].value("target", nlohmann::json::object());
      const std::string property = target.value("path", std::string());
      const int node = target.value("node", -1);
      if (property == "weights" || node < 0) continue;  // morph weights: not a pose
      const std::string what = "animation channel " + std::to_string(i) + " (" + property +
                               " of node " + std::to_string(node) + ")";
      GEARS_CHECK(size_t(node) < nodes().size(), m_path, ": ", what, " targets no node");
      GEARS_CHECK(property == "translation" || property == "rotation" || property == "scale",
                  m_path, ": ", what, " animates '", property, "'");
      const int sampler = channels[i].value("sampler", -1);
      GEARS_CHECK(sampler >= 0 && size_t(sampler) < samplers.size(), m_path, ": ", what,
                  " has no sampler");
      const nlohmann::json& s = samplers[size_t(sampler)];
      Channel ch;
      ch.path = property;
      ch.interpolation = s.value("interpolation", std::string("LINEAR"));
      GEARS_CHECK(ch.interpolation == "LINEAR" || ch.interpolation == "STEP" ||
                      ch.interpolation == "CUBICSPLINE",
                  m_path, ": ", what, " has interpolation '", ch.interpolation,
                  "'; glTF has STEP, LINEAR and CUBICSPLINE");
      ch.components = ch.path == "rotation" ? 4 : 3;
      ch.times = read_accessor(s.value("input", -1), 1, what + " times");
      ch.values = read_accessor(s.value("output", -1), ch.components, what + " values");
      const size_t per_key = ch.interpolation == "CUBICSPLINE" ? 3 : 1;
      GEARS_CHECK(!ch.times.empty() &&
                      ch.values.size() == ch.times.size() * per_key * size_t(ch.components),
                  m_path, ": ", what, " has ", ch.times.size(), " key times but ",
                  ch.values.size() / size_t(ch.components), " values");
      GEARS_CHECK(std::is_sorted(ch.times.begin(), ch.times.end()), m_path, ": ", what,
                  " has key times out of order");
      m_first = std::min(m_first, ch.times.front());
      m_last = std::max(m_last, ch.times.back());
      m_channels[node].push_back(std::move(ch));
    }
  }

  /// The value of a channel at time t (glTF 2.0, Appendix C: interpolation).
  static std::vector<double> sample(const Channel& c, double t) {
    const size_t keys = c.times.size(), n = size_t(c.components);
    const bool cubic = c.interpolation == "CUBICSPLINE";
    auto value = [&](size_t k) {
      const size_t at = cubic ? (3 * k + 1) * n : k * n;
      return std::vector<double>(c.values.begin() + long(at), c.values.begin() + long(at + n));
    };
    if (t <= c.times.front() || keys == 1) return value(0);
    if (t >= c.times.back()) return value(keys - 1);
    const size_t k =
        size_t(std::upper_bound(c.times.begin(), c.times.end(), t) - c.times.begin()) - 1;
    if (c.interpolation == "STEP") return value(k);
    const double dt = c.times[k + 1] - c.times[k];
    const double s = dt > 0 ? (t - c.times[k]) / dt : 0.0;
    const std::vector<double> a = value(k), b = value(k + 1);
    std::vector<double> out(n);
    if (cubic) {
      const double s2 = s * s, s3 = s2 * s;
      for (size_t i = 0; i < n; ++i) {
        const double out_tangent = c.values[(3 * k + 2) * n + i];
        const double in_tangent = c.values[(3 * (k + 1)) * n + i];
        out[i] = (2 * s3 - 3 * s2 + 1) * a[i] + (s3 - 2 * s2 + s) * dt * out_tangent +
                 (-2 * s3 + 3 * s2) * b[i] + (s3 - s2) * dt * in_tangent;
      }
    } else if (c.path == "rotation") {
      const Eigen::Quaterniond q = slerp(Eigen::Quaterniond(a[3], a[0], a[1], a[2]),
                                         Eigen::Quaterniond(b[3], b[0], b[1], b[2]), s);
      return {q.x(), q.y(), q.z(), q.w()};
    } else {
      for (size_t i = 0; i < n; ++i) out[i] = (1 - s) * a[i] + s * b[i];
    }
    return out;
  }

  /// Node n's transform relative to its parent at time t: its matrix, or T·R·S with the
  /// animated properties in place of the node's own.
  Mat4d local(int n, double t) const {
    const nlohmann::json& node = nodes()[size_t(n)];
    const auto channels = m_channels.find(n);
    if (node.contains("matrix")) {
      GEARS_CHECK(channels == m_channels.end(), m_path, ": node '", node_name(n),
                  "' has a matrix and an animation; glTF animates only nodes with T, R, S");
      const std::vector<double> m = node["matrix"].get<std::vector<double>>();
      GEARS_CHECK(m.size() == 16, m_path, ": node '", node_name(n), "' has a matrix of ", m.size(),
                  " numbers");
      return Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::ColMajor>>(m.data());
    }
    std::vector<double> tr = numbers(node, "translation", {0, 0, 0});
    std::vector<double> rot = numbers(node, "rotation", {0, 0, 0, 1});
    std::vector<double> sc = numbers(node, "scale", {1, 1, 1});
    if (channels != m_channels.end()) {
      for (const Channel& c : channels->second) {
        std::vector<double>& target = c.path == "translation" ? tr
                                      : c.path == "rotation"  ? rot
                                                              : sc;
        target = sample(c, t);
      }
    }
    Mat4d M = Mat4d::Identity();
    M.topLeftCorner<3, 3>() =
        Eigen::Quaterniond(rot[3], rot[0], rot[1], rot[2]).normalized().toRotationMatrix() *
        Eigen::Vector3d(sc[0], sc[1], sc[2]).asDiagonal();
    M.topRightCorner<3, 1>() = Eigen::Vector3d(tr[0], tr[1], tr[2]);
    return M;
  }

  std::string m_path;
  gltf::Document m_doc;
  const nlohmann::json* m_nodes = nullptr;  ///< the document's nodes
  std::vector<int> m_parent;
  std::map<int, std::vector<Channel>> m_channels;
  double m_first = std::numeric_limits<double>::infinity();
  double m_last = -std::numeric_limits<double>::infinity();
};

/// The gears extras' role of a node ("object", "hand", "markers"), or "".
std::string gears_role(const nlohmann::json& node) {
  const nlohmann::json* g =
      node.contains("extras") && node["extras"].is_object() && node["extras"].contains("gears")
          ? &node["extras"]["gears"]
          : nullptr;
  return g && g->is_object() ? g->value("role", std::string()) : std::string();
}

std::string quoted_names(const GltfScene& s, const std::vector<int>& nodes) {
  std::ostringstream o;
  for (size_t i = 0; i < nodes.size(); ++i)
    o << (i ? ", " : "") << "'" << s.node_name(nodes[i]) << "'";
  return nodes.empty() ? "none" : o.str();
}

int node_named(const GltfScene& s, const std::string& name, const char* option) {
  std::vector<int> all;
  for (size_t n = 0; n < s.nodes().size(); ++n) {
    if (s.node_name(int(n)) == name) return int(n);
    all.push_back(int(n));
  }
  GEARS_FAIL(s.path(), ": no node named '", name, "' (", option, "); its nodes are ",
             quoted_names(s, all));
}

/// The wrist: --wrist, else the one node named "wrist" or "… wrist", else the root joint of
/// the only skin.
int find_wrist(const GltfScene& s, const std::string& name) {
  if (!name.empty()) return node_named(s, name, "--wrist");
  std::vector<int> named;
  for (size_t n = 0; n < s.nodes().size(); ++n) {
    const std::string nm = s.node_name(int(n));
    if (nm == "wrist" || (nm.size() > 6 && nm.compare(nm.size() - 6, 6, " wrist") == 0))
      named.push_back(int(n));
  }
  if (named.size() == 1) return named[0];
  GEARS_CHECK(named.empty(), s.path(), ": ", named.size(), " nodes could be the wrist (",
              quoted_names(s, named), "); choose one with --wrist NODE");
  const nlohmann::json& skins = member(s.json(), "skins");
  bool morph_hand = false;  // a gears export without --rig: the hand is vertices, no joints
  for (const nlohmann::json& node : s.nodes())
    morph_hand |= gears_role(node) == "hand" && !node.contains("skin");
  GEARS_CHECK(skins.size() == 1 && !skins[0].value("joints", std::vector<int>{}).empty(), s.path(),
              ": no node named 'wrist' and ", skins.size(), " skins; ",
              morph_hand ? "its hand is a morph target per frame, which has no wrist to read: "
                           "export the sequence with gears export --rig"
                         : "name the node that carries the wrist with --wrist NODE (gears "
                           "export --rig writes one)");
  if (skins[0].contains("skeleton")) return skins[0]["skeleton"];
  const std::vector<int> joints = skins[0]["joints"];
  for (int j : joints) {
    bool parent_in_skin = false;
    for (int k : joints)
      for (int c : s.nodes()[size_t(k)].value("children", std::vector<int>{}))
        parent_in_skin |= c == j;
    if (!parent_in_skin) return j;
  }
  GEARS_FAIL(s.path(), ": the skin's joints have no root; name the wrist with --wrist NODE");
}

/// The object: --object, else the one node a gears export marks as an object, else the one
/// node with a mesh of its own that is not skinned, not a gears hand and not a gears marker.
int find_object(const GltfScene& s, const std::string& name) {
  if (!name.empty()) return node_named(s, name, "--object");
  const nlohmann::json& nodes = s.nodes();
  std::vector<int> marked, meshes;
  std::vector<bool> marker(nodes.size(), false);
  for (size_t n = 0; n < nodes.size(); ++n)
    if (gears_role(nodes[n]) == "markers")
      for (int c : nodes[n].value("children", std::vector<int>{})) marker.at(size_t(c)) = true;
  // A mesh that several nodes share is an instance (gears' joint markers, after a tool drops
  // the extras that mark them), not the object.
  std::map<int, int> users;
  for (const nlohmann::json& node : nodes)
    if (node.contains("mesh")) ++users[node["mesh"].get<int>()];
  for (size_t n = 0; n < nodes.size(); ++n) {
    if (gears_role(nodes[n]) == "object") marked.push_back(int(n));
    if (nodes[n].contains("mesh") && !nodes[n].contains("skin") && gears_role(nodes[n]) != "hand" &&
        !marker[n] && users[nodes[n]["mesh"].get<int>()] == 1)
      meshes.push_back(int(n));
  }
  const std::vector<int>& found = marked.empty() ? meshes : marked;
  GEARS_CHECK(found.size() == 1, s.path(), ": ", found.size(), " nodes could be the object (",
              quoted_names(s, found), "); choose one with --object NODE");
  return found[0];
}

/// The object node's mesh in its own frame: every triangle primitive's positions and indices.
void read_object_mesh(const GltfScene& s, int node, Points& verts, Faces& faces) {
  const nlohmann::json& n = s.nodes()[size_t(node)];
  GEARS_CHECK(n.contains("mesh"), s.path(), ": the object node '", s.node_name(node),
              "' has no mesh; choose the node that holds the object's mesh with --object NODE");
  const nlohmann::json& meshes = member(s.json(), "meshes");
  const size_t m = n["mesh"];
  GEARS_CHECK(m < meshes.size(), s.path(), ": node '", s.node_name(node), "' has mesh ", m,
              ", which does not exist");
  const nlohmann::json& mesh = meshes[m];
  const nlohmann::json& primitives = member(mesh, "primitives");
  std::vector<double> xyz;
  std::vector<int32_t> idx;
  for (size_t p = 0; p < primitives.size(); ++p) {
    const nlohmann::json& prim = primitives[p];
    const std::string what =
        "mesh '" + mesh.value("name", std::string()) + "' primitive " + std::to_string(p);
    const int mode = prim.value("mode", kTriangles);
    if (mode != kTriangles) {
      log_warn(s.path() + ": " + what + " is not a triangle list (mode " + std::to_string(mode) +
               "); left out of the object");
      continue;
    }
    const nlohmann::json& attributes = member(prim, "attributes");
    GEARS_CHECK(attributes.contains("POSITION"), s.path(), ": ", what, " has no POSITION");
    const std::vector<double> v = s.read_accessor(attributes["POSITION"], 3, what + " POSITION");
    const auto base = static_cast<int32_t>(xyz.size() / 3);
    const auto count = static_cast<int32_t>(v.size() / 3);
    xyz.insert(xyz.end(), v.begin(), v.end());
    std::vector<double> ids;
    if (prim.contains("indices")) {
      ids = s.read_accessor(prim["indices"], 1, what + " indices");
    } else {
      for (int32_t i = 0; i < count; ++i) ids.push_back(i);
    }
    GEARS_CHECK(ids.size() % 3 == 0, s.path(), ": ", what, " has ", ids.size(),
                " indices, not a multiple of 3");
    for (double i : ids) {
      GEARS_CHECK(i >= 0 && i < count, s.path(), ": ", what, " uses vertex ", i, " of ", count);
      idx.push_back(base + static_cast<int32_t>(i));
    }
  }
  GEARS_CHECK(!idx.empty(), s.path(), ": the object node '", s.node_name(node),
              "' has no triangles");
  verts = Eigen::Map<const PointsD>(xyz.data(), Eigen::Index(xyz.size() / 3), 3).cast<float>();
  faces = Eigen::Map<const Faces>(idx.data(), Eigen::Index(idx.size() / 3), 3);
}

/// What a gears rig records on the skinned mesh whose skin holds `wrist` (gears extras:
/// side, betas), or null.
const nlohmann::json* rig_record(const GltfScene& s, int wrist) {
  const nlohmann::json& skins = member(s.json(), "skins");
  for (const nlohmann::json& node : s.nodes()) {
    if (!node.contains("skin") || gears_role(node) != "hand") continue;
    const size_t k = node["skin"];
    if (k >= skins.size()) continue;
    const std::vector<int> joints = skins[k].value("joints", std::vector<int>{});
    if (std::find(joints.begin(), joints.end(), wrist) != joints.end())
      return &node["extras"]["gears"];
  }
  return nullptr;
}

/// The 16 joint nodes of the gears rig whose wrist is `wrist` ("<hand> wrist" and its fellows
/// "<hand> index1", …, MANO order), or none when any is missing.
std::vector<int> gears_rig_joints(const GltfScene& s, int wrist) {
  const std::string name = s.node_name(wrist);
  const std::string suffix = kJointNames[0];
  if (name.size() < suffix.size() ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return {};
  const std::string prefix = name.substr(0, name.size() - suffix.size());
  std::map<std::string, int> by_name;
  for (size_t n = 0; n < s.nodes().size(); ++n) by_name.emplace(s.node_name(int(n)), int(n));
  std::vector<int> joints;
  for (int k = 0; k < kNumSkinJoints; ++k) {
    const auto it = by_name.find(prefix + kJointNames[size_t(k)]);
    if (it == by_name.end()) return {};
    joints.push_back(it->second);
  }
  return joints;
}

/// A node's world frame at time t in gears' z-up world, split into a rotation, a translation
/// and the scale along its own axes.
struct Frame {
  Mat3d R;
  Vec3d t;
  Vec3d scale;
};

Frame frame_at(const GltfScene& s, int node, double t, const std::string& role) {
  const Mat4d W = y_up_to_z_up() * s.world(node, t);
  Frame f;
  const Mat3d A = W.topLeftCorner<3, 3>();
  f.scale = A.colwise().norm().transpose();
  GEARS_CHECK(f.scale.minCoeff() > 1e-9, s.path(), ": the ", role, " node '", s.node_name(node),
              "' is scaled to zero at time ", t, " s");
  f.R = A * f.scale.cwiseInverse().asDiagonal();
  GEARS_CHECK(is_rotation(f.R, 1e-3), s.path(), ": the ", role, " node '", s.node_name(node),
              "' is sheared or mirrored at time ", t,
              " s; gears reads rigid motion (with a constant scale on the object)");
  f.t = W.topRightCorner<3, 1>();
  return f;
}

}  // namespace

GltfTask read_gltf_task(const std::string& path, const GltfTaskOptions& options) {
  const GltfScene scene(path);
  GEARS_CHECK(options.side.empty() || options.side == "right" || options.side == "left",
              "--side must be right or left, not '", options.side, "'");
  GEARS_CHECK(scene.animated(), path,
              ": the scene has no animation; a task needs the wrist's (and the object's) motion");
  const int wrist = find_wrist(scene, options.wrist_node);
  const std::vector<int> rig = gears_rig_joints(scene, wrist);
  const int object = find_object(scene, options.object_node);
  double fps = options.fps;
  if (fps <= 0) {
    const nlohmann::json& scenes = member(scene.json(), "scenes");
    const size_t which = scene.json().value("scene", size_t(0));
    const nlohmann::json extras = which < scenes.size()
                                      ? scenes[which].value("extras", nlohmann::json::object())
                                      : nlohmann::json::object();
    fps = extras.contains("gears") && extras["gears"].is_object()
              ? extras["gears"].value("fps", 30.0)
              : 30.0;
  }
  GEARS_CHECK(std::isfinite(fps) && fps > 0, "--fps must be positive, not ", fps);
  const double duration = scene.last_key() - scene.first_key();
  const int T = static_cast<int>(std::floor(duration * fps + 1e-6)) + 1;

  GltfTask out;
  Sequence& task = out.task;
  task.fps = fps;
  const nlohmann::json* record = rig_record(scene, wrist);
  const std::string recorded = record ? record->value("side", std::string()) : std::string();
  out.side_known = !options.side.empty() || !recorded.empty();
  task.side = !options.side.empty() ? options.side : !recorded.empty() ? recorded : "right";
  if (record && record->contains("betas") && record->at("betas").is_array()) {
    const std::vector<float> betas = record->at("betas").get<std::vector<float>>();
    task.hand_betas = Eigen::Map<const Eigen::VectorXf>(betas.data(), Eigen::Index(betas.size()));
  }
  read_object_mesh(scene, object, task.obj_verts, task.obj_faces);
  task.obj_transl.resize(T, 3);
  task.obj_orient.resize(T, 3);
  task.wrist_pos.resize(T, 3);
  task.wrist_orient.resize(T, 3);
  Vec3d object_scale = Vec3d::Ones();
  for (int k = 0; k < T; ++k) {
    const double t = scene.first_key() + k / fps;
    const Frame o = frame_at(scene, object, t, "object");
    if (k == 0) object_scale = o.scale;
    GEARS_CHECK((o.scale - object_scale).cwiseAbs().maxCoeff() <= 1e-4 * object_scale.maxCoeff(),
                path, ": the object node '", scene.node_name(object),
                "' changes its scale at frame ", k, " (", t,
                " s); a task's object is rigid: bake the scale into its mesh");
    const Frame w = frame_at(scene, wrist, t, "wrist");
    if (k == 0 && (w.scale - Vec3d::Ones()).cwiseAbs().maxCoeff() > 1e-2)
      log_warn(path + ": the wrist node '" + scene.node_name(wrist) +
               "' is scaled; gears' hand keeps its own size, so the scale is ignored");
    task.obj_transl.row(k) = o.t.cast<float>().transpose();
    task.obj_orient.row(k) = matrix_to_axis_angle(o.R).cast<float>().transpose();
    task.wrist_pos.row(k) = w.t.cast<float>().transpose();
    task.wrist_orient.row(k) = matrix_to_axis_angle(w.R).cast<float>().transpose();
    if (!rig.empty()) {
      if (k == 0) out.rig_joints.resize(T, 3 * kNumSkinJoints);
      for (int j = 0; j < kNumSkinJoints; ++j)
        out.rig_joints.block<1, 3>(k, 3 * j) =
            frame_at(scene, rig[size_t(j)], t, "rig joint").t.cast<float>().transpose();
    }
  }
  task.obj_verts = task.obj_verts * object_scale.cast<float>().asDiagonal();
  task.validate(path);
  return out;
}

}  // namespace gears
