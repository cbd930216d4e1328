/// @file
/// @brief Animated .glb export with tinygltf (Debian's shared libtinygltf holds the
/// implementation, so TINYGLTF_IMPLEMENTATION is not defined here).
#include "gears/io/gltf_export.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/io/atomic_file.hpp"

namespace gears {

namespace {

using tinygltf::Value;

/// Accumulates every array into the single GLB buffer and describes it with accessors.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& model) : m_model(model) {
    m_model.buffers.emplace_back();
  }

  /// Adds a buffer view over `bytes` bytes (4-byte aligned, as accessors need) and returns it.
  int add_view(const void* data, size_t bytes, int target) {
    auto& buf = m_model.buffers[0].data;
    while (buf.size() % 4 != 0) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    m_model.bufferViews.push_back(view);
    return static_cast<int>(m_model.bufferViews.size()) - 1;
  }

  /// A float accessor of `count` elements of `components` floats each (SCALAR, VEC3, VEC4),
  /// with min/max when asked (glTF requires them for POSITION and animation inputs).
  int add_floats(const std::vector<float>& v, int components, int target, bool with_bounds,
                 int view = -1, size_t byte_offset = 0) {
    const size_t count = v.size() / static_cast<size_t>(components);
    if (view < 0) view = add_view(v.data(), v.size() * sizeof(float), target);
    tinygltf::Accessor acc;
    acc.bufferView = view;
    acc.byteOffset = byte_offset;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.count = count;
    acc.type = components == 1   ? TINYGLTF_TYPE_SCALAR
               : components == 3 ? TINYGLTF_TYPE_VEC3
                                 : TINYGLTF_TYPE_VEC4;
    if (with_bounds) bounds(v.data(), count, components, acc);
    m_model.accessors.push_back(acc);
    return static_cast<int>(m_model.accessors.size()) - 1;
  }

  int add_indices(const Faces& faces) {
    std::vector<uint32_t> idx(static_cast<size_t>(faces.size()));
    for (Eigen::Index i = 0; i < faces.size(); ++i)
      idx[static_cast<size_t>(i)] = static_cast<uint32_t>(faces.data()[i]);
    const int view =
        add_view(idx.data(), idx.size() * sizeof(uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Accessor acc;
    acc.bufferView = view;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    acc.count = idx.size();
    acc.type = TINYGLTF_TYPE_SCALAR;
    m_model.accessors.push_back(acc);
    return static_cast<int>(m_model.accessors.size()) - 1;
  }

  static void bounds(const float* p, size_t count, int components, tinygltf::Accessor& acc) {
    acc.minValues.assign(static_cast<size_t>(components), std::numeric_limits<double>::max());
    acc.maxValues.assign(static_cast<size_t>(components), std::numeric_limits<double>::lowest());
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < components; ++c) {
        const double x = p[i * static_cast<size_t>(components) + static_cast<size_t>(c)];
        acc.minValues[static_cast<size_t>(c)] = std::min(acc.minValues[static_cast<size_t>(c)], x);
        acc.maxValues[static_cast<size_t>(c)] = std::max(acc.maxValues[static_cast<size_t>(c)], x);
      }
  }

 private:
  tinygltf::Model& m_model;
};

std::vector<float> flatten(const Points& p) {
  return std::vector<float>(p.data(), p.data() + p.size());
}

/// Area-weighted vertex normals, unit length (glTF requires it); isolated vertices get +z.
std::vector<float> vertex_normals(const Points& v, const Faces& f) {
  PointsD n = PointsD::Zero(v.rows(), 3);
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    const Vec3d a = v.row(f(i, 0)).cast<double>().transpose();
    const Vec3d b = v.row(f(i, 1)).cast<double>().transpose();
    const Vec3d c = v.row(f(i, 2)).cast<double>().transpose();
    const Vec3d fn = (b - a).cross(c - a);  // length = 2 × area: area weighting for free
    for (int k = 0; k < 3; ++k) n.row(f(i, k)) += fn.transpose();
  }
  std::vector<float> out(static_cast<size_t>(v.rows()) * 3);
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    Vec3d ni = n.row(i).transpose();
    const double len = ni.norm();
    ni = len > 1e-20 ? Vec3d(ni / len) : Vec3d(0, 0, 1);
    for (int c = 0; c < 3; ++c) out[static_cast<size_t>(i * 3 + c)] = static_cast<float>(ni[c]);
  }
  return out;
}

int add_material(tinygltf::Model& model, const std::string& name, const Rgba& color,
                 bool double_sided) {
  tinygltf::Material m;
  m.name = name;
  m.pbrMetallicRoughness.baseColorFactor = {color[0], color[1], color[2], color[3]};
  m.pbrMetallicRoughness.metallicFactor = 0.0;
  m.pbrMetallicRoughness.roughnessFactor = 0.65;
  m.doubleSided = double_sided;
  if (color[3] < 1.0f) m.alphaMode = "BLEND";
  model.materials.push_back(m);
  return static_cast<int>(model.materials.size()) - 1;
}

void check_faces(const Faces& faces, Eigen::Index num_vertices, const std::string& what) {
  GEARS_CHECK(faces.rows() > 0, "write_glb: ", what, " has no faces");
  GEARS_CHECK(faces.minCoeff() >= 0 && faces.maxCoeff() < num_vertices, "write_glb: ", what,
              " has face indices outside [0, ", num_vertices, ")");
}

void check_finite(const float* p, size_t n, const std::string& what) {
  for (size_t i = 0; i < n; ++i)
    GEARS_CHECK(std::isfinite(p[i]), "write_glb: ", what, " has a non-finite value at element ", i);
}

/// A unit icosphere subdivided once (42 vertices, 80 faces), scaled by `radius`.
void make_sphere(float radius, Points& v, Faces& f) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<Vec3> verts = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                             {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                             {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> tris = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    verts.push_back((verts[static_cast<size_t>(a)] + verts[static_cast<size_t>(b)]) / 2.0f);
    const int id = static_cast<int>(verts.size()) - 1;
    mid.emplace(key, id);
    return id;
  };
  std::vector<Eigen::Vector3i> fine;
  for (const auto& tri : tris) {
    const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
              c = midpoint(tri[2], tri[0]);
    fine.insert(fine.end(), {{tri[0], a, c}, {tri[1], b, a}, {tri[2], c, b}, {a, b, c}});
  }
  v.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i)
    v.row(static_cast<Eigen::Index>(i)) = verts[i].normalized().transpose() * radius;
  f.resize(static_cast<Eigen::Index>(fine.size()), 3);
  for (size_t i = 0; i < fine.size(); ++i) f.row(static_cast<Eigen::Index>(i)) = fine[i];
}

/// A mesh with one primitive: POSITION, NORMAL, indices, material.
int add_mesh(tinygltf::Model& model, BufferBuilder& bb, const std::string& name,
             const Points& verts, const Faces& faces, int material) {
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.material = material;
  prim.attributes["POSITION"] =
      bb.add_floats(flatten(verts), 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  prim.attributes["NORMAL"] =
      bb.add_floats(vertex_normals(verts, faces), 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  prim.indices = bb.add_indices(faces);
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  return static_cast<int>(model.meshes.size()) - 1;
}

Value gears_extras(Value::Object fields) {
  Value::Object o;
  o["gears"] = Value(std::move(fields));
  return Value(std::move(o));
}

Value number_array(const std::vector<double>& v) {
  Value::Array a;
  a.reserve(v.size());
  for (double x : v) a.push_back(std::isfinite(x) ? Value(x) : Value());  // JSON has no NaN
  return Value(std::move(a));
}

/// Quaternions (x, y, z, w as glTF stores them) of the poses, sign-continuous so that
/// interpolation between neighbouring keys takes the short way.
std::vector<float> quaternions(const std::vector<RigidTransform>& poses) {
  std::vector<float> out;
  out.reserve(poses.size() * 4);
  Eigen::Quaterniond prev(1, 0, 0, 0);
  for (size_t k = 0; k < poses.size(); ++k) {
    Eigen::Quaterniond q(poses[k].R);
    q.normalize();
    if (k > 0 && q.dot(prev) < 0) q.coeffs() *= -1.0;
    prev = q;
    out.insert(out.end(), {static_cast<float>(q.x()), static_cast<float>(q.y()),
                           static_cast<float>(q.z()), static_cast<float>(q.w())});
  }
  return out;
}

}  // namespace

int AnimatedScene::num_frames() const {
  int t = -1;
  std::string first;
  auto take = [&](Eigen::Index n, const std::string& what) {
    if (t < 0) {
      t = static_cast<int>(n);
      first = what;
    }
    GEARS_CHECK(n == t, "AnimatedScene: ", what, " has ", n, " frames but ", first, " has ", t,
                "; every track needs the same number of frames");
  };
  for (const auto& o : objects)
    take(static_cast<Eigen::Index>(o.poses.size()), "object '" + o.name + "'");
  for (const auto& h : hands) take(h.vertices.rows(), "hand '" + h.name + "'");
  for (const auto& m : markers) take(m.points.rows(), "markers '" + m.name + "'");
  for (const auto& [name, values] : figures)
    take(static_cast<Eigen::Index>(values.size()), "figure '" + name + "'");
  GEARS_CHECK(t >= 1, "AnimatedScene: no track has any frame; add an object, hand or markers");
  return t;
}

void write_glb(const AnimatedScene& scene, const std::string& path,
               const GltfExportOptions& options) {
  const int T = scene.num_frames();
  GEARS_CHECK(std::isfinite(scene.fps) && scene.fps > 0, "write_glb: fps must be > 0, got ",
              scene.fps);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = options.generator;
  BufferBuilder bb(model);

  std::vector<float> times(static_cast<size_t>(T));
  for (int k = 0; k < T; ++k) times[static_cast<size_t>(k)] = static_cast<float>(k / scene.fps);
  int time_acc = -1;  // made on first use: an accessor nobody uses draws a validator warning
  auto times_accessor = [&] {
    if (time_acc < 0) time_acc = bb.add_floats(times, 1, 0, true);
    return time_acc;
  };

  tinygltf::Animation anim;
  anim.name = "gears";
  auto add_channel = [&](int node, const std::string& property, const std::vector<float>& values,
                         int components, const std::string& interpolation) {
    tinygltf::AnimationSampler s;
    s.input = times_accessor();
    s.output = bb.add_floats(values, components, 0, false);
    s.interpolation = interpolation;
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(anim.samplers.size()) - 1;
    c.target_node = node;
    c.target_path = property;
    anim.channels.push_back(c);
  };
  auto add_node = [&](tinygltf::Node node) {
    model.nodes.push_back(std::move(node));
    return static_cast<int>(model.nodes.size()) - 1;
  };

  tinygltf::Node root;
  root.name = "gears_root";
  if (scene.z_up) {
    // −90° about x maps (x, y, z) ↦ (x, z, −y): world +z becomes glTF's +y.
    const double s = std::sqrt(0.5);
    root.rotation = {-s, 0.0, 0.0, s};
  }
  const int root_id = add_node(root);
  std::vector<int> children;

  // Objects: rigid, animated translation + rotation.
  for (const auto& obj : scene.objects) {
    const std::string what = "object '" + obj.name + "'";
    GEARS_CHECK(obj.vertices.rows() > 0, "write_glb: ", what, " has no vertices");
    check_faces(obj.faces, obj.vertices.rows(), what);
    check_finite(obj.vertices.data(), static_cast<size_t>(obj.vertices.size()), what);
    const int mat = add_material(model, obj.name, obj.color, false);
    tinygltf::Node node;
    node.name = obj.name;
    node.mesh = add_mesh(model, bb, obj.name, obj.vertices, obj.faces, mat);

    std::vector<float> trans;
    trans.reserve(static_cast<size_t>(T) * 3);
    for (const auto& p : obj.poses) {
      GEARS_CHECK(p.R.allFinite() && p.t.allFinite(), "write_glb: ", what,
                  " has a non-finite pose");
      for (int c = 0; c < 3; ++c) trans.push_back(static_cast<float>(p.t[c]));
    }
    const std::vector<float> rot = quaternions(obj.poses);
    node.translation = {trans[0], trans[1], trans[2]};
    node.rotation = {rot[0], rot[1], rot[2], rot[3]};

    Value::Object ex;
    ex["role"] = Value(std::string("object"));
    ex["name"] = Value(obj.name);
    if (!obj.contact.indices.empty()) {
      GEARS_CHECK(static_cast<int>(obj.contact.indices.size()) == T &&
                      obj.contact.values.size() == obj.contact.indices.size(),
                  "write_glb: ", what, " contact track needs ", T, " frames of indices and values");
      Value::Array idx_frames, val_frames;
      for (int k = 0; k < T; ++k) {
        const auto& ind = obj.contact.indices[static_cast<size_t>(k)];
        const auto& val = obj.contact.values[static_cast<size_t>(k)];
        GEARS_CHECK(ind.size() == val.size(), "write_glb: ", what, " contact frame ", k, " has ",
                    ind.size(), " indices but ", val.size(), " values");
        Value::Array ia, va;
        for (size_t i = 0; i < ind.size(); ++i) {
          GEARS_CHECK(ind[i] >= 0 && ind[i] < obj.vertices.rows(), "write_glb: ", what,
                      " contact frame ", k, " has vertex index ", ind[i], " out of range");
          ia.emplace_back(static_cast<int>(ind[i]));
          va.emplace_back(static_cast<double>(val[i]));
        }
        idx_frames.emplace_back(std::move(ia));
        val_frames.emplace_back(std::move(va));
      }
      Value::Object contact;
      contact["indices"] = Value(std::move(idx_frames));
      contact["values"] = Value(std::move(val_frames));
      ex["contact"] = Value(std::move(contact));
    }
    node.extras = gears_extras(std::move(ex));
    const int id = add_node(node);
    children.push_back(id);
    if (T > 1) {
      add_channel(id, "translation", trans, 3, "LINEAR");
      add_channel(id, "rotation", rot, 4, "LINEAR");
    }
  }

  // Hands: base shape = frame 0, morph target k−1 = frame k − frame 0, one-hot weights.
  for (const auto& hand : scene.hands) {
    const std::string what = "hand '" + hand.name + "'";
    GEARS_CHECK(hand.vertices.cols() > 0 && hand.vertices.cols() % 3 == 0, "write_glb: ", what,
                " vertices must be T by 3V, got ", hand.vertices.cols(), " columns");
    const Eigen::Index V = hand.vertices.cols() / 3;
    check_faces(hand.faces, V, what);
    check_finite(hand.vertices.data(), static_cast<size_t>(hand.vertices.size()), what);
    const Points base = Eigen::Map<const Points>(hand.vertices.row(0).data(), V, 3);
    const int mat = add_material(model, hand.name, hand.color, true);
    const int mesh_id = add_mesh(model, bb, hand.name, base, hand.faces, mat);

    const int num_targets = T - 1;
    if (num_targets > 0) {
      // One buffer view holds every target; each target is an accessor at its own offset.
      std::vector<float> deltas(static_cast<size_t>(num_targets) * static_cast<size_t>(V) * 3);
      for (int k = 1; k < T; ++k)
        for (Eigen::Index i = 0; i < V * 3; ++i)
          deltas[static_cast<size_t>(k - 1) * static_cast<size_t>(V * 3) + static_cast<size_t>(i)] =
              hand.vertices(k, i) - hand.vertices(0, i);
      const int view =
          bb.add_view(deltas.data(), deltas.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
      // Accessors sharing a vertex buffer view must state its stride (glTF 2.0 §3.6.2.4).
      model.bufferViews[static_cast<size_t>(view)].byteStride = 3 * sizeof(float);
      auto& prim = model.meshes[static_cast<size_t>(mesh_id)].primitives[0];
      for (int k = 0; k < num_targets; ++k) {
        const size_t off = static_cast<size_t>(k) * static_cast<size_t>(V) * 3;
        tinygltf::Accessor acc;
        acc.bufferView = view;
        acc.byteOffset = off * sizeof(float);
        acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        acc.count = static_cast<size_t>(V);
        acc.type = TINYGLTF_TYPE_VEC3;
        BufferBuilder::bounds(deltas.data() + off, static_cast<size_t>(V), 3, acc);
        model.accessors.push_back(acc);
        prim.targets.push_back({{"POSITION", static_cast<int>(model.accessors.size()) - 1}});
      }
      model.meshes[static_cast<size_t>(mesh_id)].weights.assign(static_cast<size_t>(num_targets),
                                                                0.0);
    }
    tinygltf::Node node;
    node.name = hand.name;
    node.mesh = mesh_id;
    Value::Object ex;
    ex["role"] = Value(std::string("hand"));
    ex["name"] = Value(hand.name);
    ex["num_vertices"] = Value(static_cast<int>(V));
    ex["morph"] = Value(std::string("frame k = base + target k-1 (k >= 1)"));
    node.extras = gears_extras(std::move(ex));
    const int id = add_node(node);
    children.push_back(id);
    if (num_targets > 0) {
      std::vector<float> w(static_cast<size_t>(T) * static_cast<size_t>(num_targets), 0.0f);
      for (int k = 1; k < T; ++k)
        w[static_cast<size_t>(k) * static_cast<size_t>(num_targets) + static_cast<size_t>(k - 1)] =
            1.0f;
      add_channel(id, "weights", w, 1, options.linear_hands ? "LINEAR" : "STEP");
    }
  }

  // Markers: a group node per track, one sphere node per point.
  for (const auto& mk : scene.markers) {
    const std::string what = "markers '" + mk.name + "'";
    GEARS_CHECK(mk.points.cols() > 0 && mk.points.cols() % 3 == 0, "write_glb: ", what,
                " points must be T by 3J, got ", mk.points.cols(), " columns");
    GEARS_CHECK(mk.radius > 0, "write_glb: ", what, " radius must be > 0");
    check_finite(mk.points.data(), static_cast<size_t>(mk.points.size()), what);
    const Eigen::Index J = mk.points.cols() / 3;
    Points sv;
    Faces sf;
    make_sphere(mk.radius, sv, sf);
    const int mat = add_material(model, mk.name, mk.color, false);
    const int mesh_id = add_mesh(model, bb, mk.name + "_sphere", sv, sf, mat);
    tinygltf::Node group;
    group.name = mk.name;
    Value::Object ex;
    ex["role"] = Value(std::string("markers"));
    ex["name"] = Value(mk.name);
    ex["count"] = Value(static_cast<int>(J));
    group.extras = gears_extras(std::move(ex));
    const int group_id = add_node(group);
    children.push_back(group_id);
    for (Eigen::Index j = 0; j < J; ++j) {
      tinygltf::Node n;
      n.name = mk.name + "_" + std::to_string(j);
      n.mesh = mesh_id;
      std::vector<float> tr(static_cast<size_t>(T) * 3);
      for (int k = 0; k < T; ++k)
        for (int c = 0; c < 3; ++c) tr[static_cast<size_t>(k * 3 + c)] = mk.points(k, j * 3 + c);
      n.translation = {tr[0], tr[1], tr[2]};
      const int id = add_node(n);
      model.nodes[static_cast<size_t>(group_id)].children.push_back(id);
      if (T > 1) add_channel(id, "translation", tr, 3, "LINEAR");
    }
  }
  model.nodes[static_cast<size_t>(root_id)].children = children;
  if (!anim.channels.empty()) model.animations.push_back(anim);

  tinygltf::Scene sc;
  sc.name = "gears";
  sc.nodes = {root_id};
  Value::Object ex;
  ex["fps"] = Value(scene.fps);
  ex["num_frames"] = Value(T);
  ex["z_up"] = Value(scene.z_up);
  Value::Object figs;
  for (const auto& [name, values] : scene.figures) figs[name] = number_array(values);
  ex["figures"] = Value(std::move(figs));
  sc.extras = gears_extras(std::move(ex));
  model.scenes.push_back(sc);
  model.defaultScene = 0;

  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);
  GEARS_CHECK(model.buffers[0].data.size() < (size_t(1) << 31), "write_glb: ", path,
              ": the binary data (", model.buffers[0].data.size(),
              " bytes) is too large for one .glb; export fewer frames");

  AtomicFile out(path);
  tinygltf::TinyGLTF writer;
  GEARS_CHECK(writer.WriteGltfSceneToStream(&model, out.stream(), false, true), "write_glb: ", path,
              ": tinygltf failed to serialise the scene");
  out.commit();
}

}  // namespace gears
