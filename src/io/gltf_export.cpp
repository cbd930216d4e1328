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
#include "gears/core/rotation.hpp"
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

  /// An UNSIGNED_SHORT VEC4 vertex attribute (a skin's JOINTS_0).
  int add_joint_ids(const SkinnedHandTrack::Influences& ids) {
    std::vector<uint16_t> v(static_cast<size_t>(ids.size()));
    for (Eigen::Index i = 0; i < ids.size(); ++i)
      v[static_cast<size_t>(i)] = static_cast<uint16_t>(ids.data()[i]);
    tinygltf::Accessor acc;
    acc.bufferView = add_view(v.data(), v.size() * sizeof(uint16_t), TINYGLTF_TARGET_ARRAY_BUFFER);
    acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    acc.count = static_cast<size_t>(ids.rows());
    acc.type = TINYGLTF_TYPE_VEC4;
    m_model.accessors.push_back(acc);
    return static_cast<int>(m_model.accessors.size()) - 1;
  }

  /// A MAT4 float accessor (column-major 4×4 matrices, e.g. inverse bind matrices).
  int add_matrices(const std::vector<float>& column_major) {
    tinygltf::Accessor acc;
    acc.bufferView = add_view(column_major.data(), column_major.size() * sizeof(float), 0);
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.count = column_major.size() / 16;
    acc.type = TINYGLTF_TYPE_MAT4;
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

/// Quaternions (x, y, z, w as glTF stores them) of `count` rotations rotation(k),
/// sign-continuous so that interpolation between neighbouring keys takes the short way.
template <class RotationAt>
std::vector<float> continuous_quaternions(size_t count, RotationAt&& rotation) {
  std::vector<float> out;
  out.reserve(count * 4);
  Eigen::Quaterniond prev(1, 0, 0, 0);
  for (size_t k = 0; k < count; ++k) {
    Eigen::Quaterniond q = rotation(k);
    q.normalize();
    if (k > 0 && q.dot(prev) < 0) q.coeffs() *= -1.0;
    prev = q;
    out.insert(out.end(), {static_cast<float>(q.x()), static_cast<float>(q.y()),
                           static_cast<float>(q.z()), static_cast<float>(q.w())});
  }
  return out;
}

std::vector<float> quaternions(const std::vector<RigidTransform>& poses) {
  return continuous_quaternions(poses.size(),
                                [&](size_t k) { return Eigen::Quaterniond(poses[k].R); });
}

/// Joint j's local rotation at every frame of a rig.
std::vector<float> joint_quaternions(const SkinnedHandTrack& rig, int j) {
  return continuous_quaternions(static_cast<size_t>(rig.num_frames()), [&](size_t k) {
    const Vec3d aa =
        rig.rotations.block<1, 3>(static_cast<Eigen::Index>(k), 3 * j).transpose().cast<double>();
    return axis_angle_to_quaternion(aa);
  });
}

/// The rig's inverse bind matrices, column-major: joint j's rest frame is the translation to
/// its rest position (the rest pose has no rotation), so its inverse is T(−J_j).
std::vector<float> inverse_bind_matrices(const SkinnedHandTrack& rig) {
  std::vector<float> out;
  for (Eigen::Index j = 0; j < rig.rest_joints.rows(); ++j) {
    const Vec3 J = rig.rest_joints.row(j).transpose();
    out.insert(out.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -J.x(), -J.y(), -J.z(), 1});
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
  for (const auto& r : rigs) take(r.num_frames(), "rig '" + r.name + "'");
  for (const auto& m : markers) take(m.points.rows(), "markers '" + m.name + "'");
  for (const auto& [name, values] : figures)
    take(static_cast<Eigen::Index>(values.size()), "figure '" + name + "'");
  GEARS_CHECK(t >= 1, "AnimatedScene: no track has any frame; add an object, hand or markers");
  return t;
}

void SkinnedHandTrack::validate() const {
  const std::string what = "write_glb: rig '" + name + "'";
  const Eigen::Index V = rest_vertices.rows(), J = rest_joints.rows();
  GEARS_CHECK(V > 0 && J > 0, what, " has no vertices or no joints");
  check_faces(faces, V, "rig '" + name + "'");
  GEARS_CHECK(static_cast<Eigen::Index>(parents.size()) == J, what, " has ", parents.size(),
              " parents for ", J, " joints");
  GEARS_CHECK(parents[0] == -1, what, ": joint 0 must be the root (parent −1)");
  for (Eigen::Index j = 1; j < J; ++j)
    GEARS_CHECK(parents[size_t(j)] >= 0 && parents[size_t(j)] < j, what, ": joint ", j,
                " has parent ", parents[size_t(j)], "; every parent must come before its child");
  GEARS_CHECK(joint_names.empty() || static_cast<Eigen::Index>(joint_names.size()) == J, what,
              " has ", joint_names.size(), " joint names for ", J, " joints");
  GEARS_CHECK(joint_ids.rows() == V && joint_weights.rows() == V, what,
              ": joint_ids and joint_weights need one row per vertex (", V, ")");
  for (Eigen::Index v = 0; v < V; ++v) {
    for (int i = 0; i < 4; ++i) {
      GEARS_CHECK(joint_ids(v, i) >= 0 && joint_ids(v, i) < J, what, ": vertex ", v,
                  " names joint ", joint_ids(v, i), " of ", J);
      if (joint_weights(v, i) == 0.0f) {
        GEARS_CHECK(joint_ids(v, i) == 0, what, ": vertex ", v, " names joint ", joint_ids(v, i),
                    " at weight 0; an unused influence must name joint 0");
        continue;
      }
      for (int k = 0; k < i; ++k)
        GEARS_CHECK(joint_weights(v, k) == 0.0f || joint_ids(v, k) != joint_ids(v, i), what,
                    ": vertex ", v, " names joint ", joint_ids(v, i), " twice");
    }
    GEARS_CHECK(
        joint_weights.row(v).minCoeff() >= 0 && std::abs(joint_weights.row(v).sum() - 1.0f) < 1e-4f,
        what, ": the weights of vertex ", v, " must be non-negative and sum to 1");
  }
  GEARS_CHECK(rotations.cols() == 3 * J && translation.rows() == rotations.rows(), what,
              ": rotations must be T by 3J (J = ", J, ") and translation T by 3, got ",
              rotations.rows(), " by ", rotations.cols(), " and ", translation.rows(), " rows");
  check_finite(rest_vertices.data(), static_cast<size_t>(rest_vertices.size()), what);
  check_finite(rotations.data(), static_cast<size_t>(rotations.size()), what);
  check_finite(translation.data(), static_cast<size_t>(translation.size()), what);
}

Points SkinnedHandTrack::skin(int frame) const {
  GEARS_CHECK(frame >= 0 && frame < num_frames(), "rig '", name, "': no frame ", frame, " of ",
              num_frames());
  const Eigen::Index J = rest_joints.rows();
  std::vector<Mat3d> G(static_cast<size_t>(J));
  std::vector<Vec3d> t(static_cast<size_t>(J));
  for (Eigen::Index j = 0; j < J; ++j) {
    const Mat3d R =
        axis_angle_to_matrix(rotations.block<1, 3>(frame, 3 * j).transpose().cast<double>());
    const Vec3d Jj = rest_joints.row(j).transpose().cast<double>();
    const int p = parents[static_cast<size_t>(j)];
    if (p < 0) {
      G[size_t(j)] = R;
      t[size_t(j)] = Jj;
    } else {
      const Vec3d Jp = rest_joints.row(p).transpose().cast<double>();
      G[size_t(j)] = G[size_t(p)] * R;
      t[size_t(j)] = t[size_t(p)] + G[size_t(p)] * (Jj - Jp);
    }
  }
  const Vec3d transl = translation.row(frame).transpose().cast<double>();
  Points out(rest_vertices.rows(), 3);
  for (Eigen::Index v = 0; v < rest_vertices.rows(); ++v) {
    const Vec3d x = rest_vertices.row(v).transpose().cast<double>();
    Vec3d y = transl;
    for (int i = 0; i < 4; ++i) {
      const auto j = static_cast<size_t>(joint_ids(v, i));
      y += double(joint_weights(v, i)) *
           (G[j] * (x - rest_joints.row(Eigen::Index(j)).transpose().cast<double>()) + t[j]);
    }
    out.row(v) = y.transpose().cast<float>();
  }
  return out;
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

  // Rigs: the joints under the root, the skinned mesh a scene node of its own (below).
  std::vector<int> skinned_mesh_nodes;
  for (const auto& rig : scene.rigs) {
    rig.validate();
    const auto J = static_cast<int>(rig.rest_joints.rows());
    const int mat = add_material(model, rig.name, rig.color, true);
    const int mesh_id = add_mesh(model, bb, rig.name, rig.rest_vertices, rig.faces, mat);
    auto& prim = model.meshes[static_cast<size_t>(mesh_id)].primitives[0];
    prim.attributes["JOINTS_0"] = bb.add_joint_ids(rig.joint_ids);
    prim.attributes["WEIGHTS_0"] =
        bb.add_floats(std::vector<float>(rig.joint_weights.data(),
                                         rig.joint_weights.data() + rig.joint_weights.size()),
                      4, TINYGLTF_TARGET_ARRAY_BUFFER, false);

    tinygltf::Skin skin;
    skin.name = rig.name + " skeleton";
    skin.inverseBindMatrices = bb.add_matrices(inverse_bind_matrices(rig));
    for (int j = 0; j < J; ++j) {
      tinygltf::Node joint;
      joint.name = rig.name + " " +
                   (rig.joint_names.empty() ? "joint_" + std::to_string(j)
                                            : rig.joint_names[static_cast<size_t>(j)]);
      const int p = rig.parents[static_cast<size_t>(j)];
      Vec3 offset = rig.rest_joints.row(j).transpose();
      if (p >= 0)
        offset -= rig.rest_joints.row(p).transpose();
      else
        offset += rig.translation.row(0).transpose();
      joint.translation = {offset.x(), offset.y(), offset.z()};
      const std::vector<float> rot = joint_quaternions(rig, j);
      joint.rotation = {rot[0], rot[1], rot[2], rot[3]};
      const int id = add_node(joint);
      skin.joints.push_back(id);
      if (p >= 0)
        model.nodes[static_cast<size_t>(skin.joints[static_cast<size_t>(p)])].children.push_back(
            id);
      else
        children.push_back(id);
      if (T > 1) {
        const std::string interpolation = options.linear_hands ? "LINEAR" : "STEP";
        add_channel(id, "rotation", rot, 4, interpolation);
        if (p < 0) {
          std::vector<float> tr(static_cast<size_t>(T) * 3);
          for (int k = 0; k < T; ++k)
            for (int c = 0; c < 3; ++c)
              tr[static_cast<size_t>(3 * k + c)] = rig.rest_joints(0, c) + rig.translation(k, c);
          add_channel(id, "translation", tr, 3, interpolation);
        }
      }
    }
    skin.skeleton = skin.joints[0];
    model.skins.push_back(skin);

    tinygltf::Node node;
    node.name = rig.name;
    node.mesh = mesh_id;
    node.skin = static_cast<int>(model.skins.size()) - 1;
    Value::Object ex;
    ex["role"] = Value(std::string("hand"));
    ex["name"] = Value(rig.name);
    ex["num_vertices"] = Value(static_cast<int>(rig.rest_vertices.rows()));
    ex["rig"] = Value(true);
    ex["side"] = Value(rig.side);
    if (rig.betas.size() > 0) {  // tinygltf writes an empty array as null
      Value::Array betas;
      for (Eigen::Index i = 0; i < rig.betas.size(); ++i)
        betas.emplace_back(static_cast<double>(rig.betas[i]));
      ex["betas"] = Value(std::move(betas));
    }
    node.extras = gears_extras(std::move(ex));
    skinned_mesh_nodes.push_back(add_node(node));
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
  sc.nodes.insert(sc.nodes.end(), skinned_mesh_nodes.begin(), skinned_mesh_nodes.end());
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
