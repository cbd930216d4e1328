/// @brief write_glb: GLB structure read back by hand, exact morph/pose round trips, input
/// checks, and the Khronos glTF validator (node + viewer/scripts/validate.mjs).
#include "gears/io/gltf_export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gears/core/error.hpp"
#include "gltf_test_scenes.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace gears {
namespace {

using test::make_box;
using test::make_rig;

constexpr int kFrames = 12;

/// A small scene: a box moving and turning about z, a waving 4×4 grid as the "hand", three
/// markers, a contact track and a figure.
AnimatedScene make_scene() {
  AnimatedScene s;
  s.fps = 30.0;
  RigidMeshTrack obj = test::moving_box(kFrames, Vec3d(0, 0, 0.2), Vec3d(0.01, 0, 0));
  for (int k = 0; k < kFrames; ++k) {
    obj.contact.indices.push_back({k % 8, (k + 3) % 8});
    obj.contact.values.push_back({1.0f, 0.5f});
  }
  s.objects.push_back(obj);

  DeformingMeshTrack hand;
  hand.name = "prediction";
  const int n = 4;
  hand.faces.resize(2 * (n - 1) * (n - 1), 3);
  int fi = 0;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j;
      hand.faces.row(fi++) << a, a + 1, a + n;
      hand.faces.row(fi++) << a + 1, a + n + 1, a + n;
    }
  hand.vertices.resize(kFrames, n * n * 3);
  for (int k = 0; k < kFrames; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int v = i * n + j;
        hand.vertices(k, v * 3 + 0) =
            0.02f * static_cast<float>(j) + 0.005f * static_cast<float>(k);
        hand.vertices(k, v * 3 + 1) = 0.02f * static_cast<float>(i);
        hand.vertices(k, v * 3 + 2) =
            0.15f + 0.01f * std::sin(0.5f * static_cast<float>(k) + static_cast<float>(j));
      }
  s.hands.push_back(hand);

  PointTrack mk;
  mk.name = "joints";
  mk.points.resize(kFrames, 9);
  for (int k = 0; k < kFrames; ++k)
    for (int c = 0; c < 9; ++c) mk.points(k, c) = 0.01f * static_cast<float>(c + k);
  s.markers.push_back(mk);

  std::vector<double> pd(kFrames);
  for (int k = 0; k < kFrames; ++k) pd[static_cast<size_t>(k)] = 0.5 * k;
  s.figures["penetration_depth_mm"] = pd;
  return s;
}

/// Outputs stay in the build tree for inspection; every run overwrites them.
fs::path temp_dir() {
  fs::path d = fs::path(GEARS_BINARY_DIR) / "test-output" / "gltf_export";
  fs::create_directories(d);
  return d;
}

/// A parsed GLB: its JSON chunk and its BIN chunk.
struct Glb {
  json doc;
  std::vector<uint8_t> bin;

  /// The float data of accessor `a` (tightly packed floats only, as write_glb makes them).
  std::vector<float> floats(int a) const {
    const json& acc = doc["accessors"][a];
    EXPECT_EQ(acc["componentType"].get<int>(), 5126);
    const json& view = doc["bufferViews"][acc["bufferView"].get<int>()];
    const size_t off = view.value("byteOffset", size_t(0)) + acc.value("byteOffset", size_t(0));
    const std::string type = acc["type"];
    const size_t comps = type == "SCALAR" ? 1 : type == "VEC3" ? 3 : type == "MAT4" ? 16 : 4;
    std::vector<float> out(acc["count"].get<size_t>() * comps);
    EXPECT_LE(off + out.size() * 4, bin.size());
    std::memcpy(out.data(), bin.data() + off, out.size() * 4);
    return out;
  }
  const json* node(const std::string& name) const {
    for (const auto& n : doc["nodes"])
      if (n.value("name", "") == name) return &n;
    return nullptr;
  }
  int node_index(const std::string& name) const {
    for (size_t i = 0; i < doc["nodes"].size(); ++i)
      if (doc["nodes"][i].value("name", "") == name) return static_cast<int>(i);
    return -1;
  }
  /// The sampler of the channel animating `path` on node `node`.
  const json* sampler(int node, const std::string& path) const {
    const json& anim = doc["animations"][0];
    for (const auto& c : anim["channels"])
      if (c["target"]["node"] == node && c["target"]["path"] == path)
        return &anim["samplers"][c["sampler"].get<int>()];
    return nullptr;
  }
};

Glb read_glb(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  auto u32 = [&](size_t off) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + off, 4);
    return v;
  };
  Glb g;
  EXPECT_GE(bytes.size(), 28u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "glTF");
  EXPECT_EQ(u32(4), 2u);
  EXPECT_EQ(u32(8), bytes.size());
  const uint32_t json_len = u32(12);
  EXPECT_EQ(u32(16), 0x4E4F534Au);  // "JSON"
  g.doc = json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_len);
  const size_t bin_at = 20 + json_len;
  EXPECT_EQ(u32(bin_at + 4), 0x004E4942u);  // "BIN\0"
  g.bin.assign(bytes.begin() + static_cast<long>(bin_at + 8),
               bytes.begin() + static_cast<long>(bin_at + 8 + u32(bin_at)));
  return g;
}

TEST(GltfExport, StructureAndExactRoundTrip) {
  const AnimatedScene s = make_scene();
  const fs::path out = temp_dir() / "scene.glb";
  write_glb(s, out.string());
  const Glb g = read_glb(out);
  EXPECT_EQ(g.doc["asset"]["version"], "2.0");

  // Root converts +z up to +y up: a rotation of −90° about x.
  const json* root = g.node("gears_root");
  ASSERT_NE(root, nullptr);
  EXPECT_NEAR((*root)["rotation"][0].get<double>(), -std::sqrt(0.5), 1e-12);
  EXPECT_NEAR((*root)["rotation"][3].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ((*root)["children"].size(), 3u);

  // Keys at k / fps.
  const int box = g.node_index("box");
  ASSERT_GE(box, 0);
  const json* ts = g.sampler(box, "translation");
  ASSERT_NE(ts, nullptr);
  const std::vector<float> times = g.floats((*ts)["input"]);
  ASSERT_EQ(times.size(), size_t(kFrames));
  for (int k = 0; k < kFrames; ++k) EXPECT_FLOAT_EQ(times[static_cast<size_t>(k)], k / 30.0f);

  // Object translation and rotation reproduce the poses.
  const std::vector<float> tr = g.floats((*ts)["output"]);
  const std::vector<float> q = g.floats((*g.sampler(box, "rotation"))["output"]);
  for (int k = 0; k < kFrames; ++k) {
    const RigidTransform& p = s.objects[0].poses[static_cast<size_t>(k)];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(tr[static_cast<size_t>(k * 3 + c)], p.t[c], 1e-7);
    const auto i = static_cast<size_t>(k * 4);
    Eigen::Quaterniond qk(q[i + 3], q[i], q[i + 1], q[i + 2]);
    EXPECT_NEAR(qk.norm(), 1.0, 1e-6);
    EXPECT_LT((qk.toRotationMatrix() - p.R).norm(), 1e-6) << "frame " << k;
  }

  // Hand: base + target (k−1) is frame k, and the weights are one-hot on that target.
  const int hand = g.node_index("prediction");
  ASSERT_GE(hand, 0);
  const json& prim = g.doc["meshes"][g.doc["nodes"][hand]["mesh"].get<int>()]["primitives"][0];
  ASSERT_EQ(prim["targets"].size(), size_t(kFrames - 1));
  const std::vector<float> base = g.floats(prim["attributes"]["POSITION"]);
  const MatrixXfR& hv = s.hands[0].vertices;
  ASSERT_EQ(base.size(), static_cast<size_t>(hv.cols()));
  for (int k = 1; k < kFrames; ++k) {
    const std::vector<float> d = g.floats(prim["targets"][k - 1]["POSITION"]);
    for (Eigen::Index i = 0; i < hv.cols(); ++i)
      EXPECT_NEAR(base[static_cast<size_t>(i)] + d[static_cast<size_t>(i)], hv(k, i), 1e-6);
  }
  const json* ws = g.sampler(hand, "weights");
  ASSERT_NE(ws, nullptr);
  EXPECT_EQ((*ws)["interpolation"], "LINEAR");
  const std::vector<float> w = g.floats((*ws)["output"]);
  ASSERT_EQ(w.size(), size_t(kFrames * (kFrames - 1)));
  for (int k = 0; k < kFrames; ++k)
    for (int j = 0; j < kFrames - 1; ++j)
      EXPECT_EQ(w[static_cast<size_t>(k * (kFrames - 1) + j)], j == k - 1 ? 1.0f : 0.0f);

  // Markers: one animated sphere node per point.
  const json* group = g.node("joints");
  ASSERT_NE(group, nullptr);
  EXPECT_EQ((*group)["children"].size(), 3u);
  const std::vector<float> m1 =
      g.floats((*g.sampler(g.node_index("joints_1"), "translation"))["output"]);
  for (int k = 0; k < kFrames; ++k)
    for (int c = 0; c < 3; ++c)
      EXPECT_FLOAT_EQ(m1[static_cast<size_t>(k * 3 + c)], s.markers[0].points(k, 3 + c));

  // Extras: roles, figures, contact.
  EXPECT_EQ(g.doc["nodes"][hand]["extras"]["gears"]["role"], "hand");
  EXPECT_EQ(g.doc["nodes"][box]["extras"]["gears"]["role"], "object");
  const json& contact = g.doc["nodes"][box]["extras"]["gears"]["contact"];
  ASSERT_EQ(contact["indices"].size(), size_t(kFrames));
  EXPECT_EQ(contact["indices"][5][1], 0);  // (5 + 3) % 8
  EXPECT_EQ(contact["values"][5][1], 0.5);
  const json& sx = g.doc["scenes"][0]["extras"]["gears"];
  EXPECT_EQ(sx["num_frames"], kFrames);
  EXPECT_EQ(sx["fps"], 30.0);
  EXPECT_EQ(sx["figures"]["penetration_depth_mm"][4], 2.0);
}

TEST(GltfExport, StepInterpolationAndSingleFrame) {
  AnimatedScene s = make_scene();
  GltfExportOptions opt;
  opt.linear_hands = false;
  const fs::path out = temp_dir() / "step.glb";
  write_glb(s, out.string(), opt);
  const Glb g = read_glb(out);
  EXPECT_EQ((*g.sampler(g.node_index("prediction"), "weights"))["interpolation"], "STEP");

  // One frame: nothing to animate, so no animation and no morph targets.
  AnimatedScene one;
  one.hands.push_back(s.hands[0]);
  one.hands[0].vertices = s.hands[0].vertices.topRows(1);
  write_glb(one, out.string());
  const Glb g1 = read_glb(out);
  EXPECT_FALSE(g1.doc.contains("animations"));
  EXPECT_FALSE(g1.doc["meshes"][0]["primitives"][0].contains("targets"));
}

TEST(GltfExport, RejectsInconsistentInputAndLeavesNoFile) {
  const fs::path out = temp_dir() / "bad.glb";
  fs::remove(out);
  AnimatedScene s = make_scene();
  s.objects[0].poses.pop_back();
  EXPECT_THROW(write_glb(s, out.string()), Error);

  s = make_scene();
  s.hands[0].faces(0, 0) = 99;
  EXPECT_THROW(write_glb(s, out.string()), Error);

  s = make_scene();
  s.hands[0].vertices(3, 4) = std::nanf("");
  EXPECT_THROW(write_glb(s, out.string()), Error);

  s = make_scene();
  s.objects[0].contact.indices[2][0] = 8;
  EXPECT_THROW(write_glb(s, out.string()), Error);

  EXPECT_THROW(write_glb(AnimatedScene{}, out.string()), Error);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().string().find("bad.glb.tmp"), std::string::npos) << e.path();
}

TEST(GltfExport, PassesKhronosValidator) {
  if (std::system("node --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "node not installed";
  const fs::path viewer = fs::path(GEARS_SOURCE_DIR) / "viewer";
  ASSERT_TRUE(fs::exists(viewer / "node_modules" / "gltf-validator"))
      << "viewer/node_modules is missing: run scripts/setup-viewer";
  const fs::path dir = temp_dir();
  const fs::path out = dir / "validate.glb";
  AnimatedScene scene = make_scene();
  scene.rigs.push_back(make_rig());
  write_glb(scene, out.string());
  const fs::path report = dir / "report.json";
  const std::string cmd = "node '" + (viewer / "scripts" / "validate.mjs").string() + "' '" +
                          out.string() + "' > '" + report.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(report);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(rc, 0) << text;
  // The report must be the validator's, for this file, with no errors.
  const size_t brace = text.find('{');
  ASSERT_NE(brace, std::string::npos) << text;
  const json r = json::parse(text.substr(brace, text.rfind('}') - brace + 1));
  EXPECT_EQ(r["issues"]["numErrors"], 0) << text;
  EXPECT_EQ(r["info"]["animationCount"], 1) << text;
  EXPECT_EQ(r["info"]["hasMorphTargets"], true) << text;
  EXPECT_EQ(r["info"]["hasSkins"], true) << text;
  EXPECT_EQ(r["issues"]["numWarnings"], 0) << text;
}

/// Local transform of a glTF node from its translation and rotation (x, y, z, w).
Eigen::Matrix4d trs(const std::vector<float>& t, const std::vector<float>& q) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().matrix();
  m.topRightCorner<3, 1>() = Vec3d(t[0], t[1], t[2]);
  return m;
}

std::vector<float> slice(const std::vector<float>& v, size_t at, size_t n) {
  return std::vector<float>(v.begin() + static_cast<long>(at * n),
                            v.begin() + static_cast<long>(at * n + n));
}

/// Frame k of a rig as a glTF player poses it: each joint node's animated rotation (and the
/// root's translation) composed up the node tree under the root, times the inverse bind
/// matrices, blended by JOINTS_0/WEIGHTS_0; returned in the scene's z-up world.
Points glb_skinned_vertices(const Glb& g, const std::string& mesh_node, int k) {
  const json& node = *g.node(mesh_node);
  const json& skin = g.doc["skins"][node["skin"].get<int>()];
  const json& prim = g.doc["meshes"][node["mesh"].get<int>()]["primitives"][0];
  const std::vector<float> pos = g.floats(prim["attributes"]["POSITION"].get<int>());
  const std::vector<float> wts = g.floats(prim["attributes"]["WEIGHTS_0"].get<int>());
  const json& ids_acc = g.doc["accessors"][prim["attributes"]["JOINTS_0"].get<int>()];
  EXPECT_EQ(ids_acc["componentType"].get<int>(), 5123);  // UNSIGNED_SHORT
  const json& ids_view = g.doc["bufferViews"][ids_acc["bufferView"].get<int>()];
  const uint8_t* ids = g.bin.data() + ids_view.value("byteOffset", size_t(0));
  const std::vector<float> ibm = g.floats(skin["inverseBindMatrices"].get<int>());

  // Every node's parent, then each joint's world matrix at frame k.
  std::map<int, int> parent;
  for (size_t i = 0; i < g.doc["nodes"].size(); ++i)
    for (const auto& c : g.doc["nodes"][i].value("children", json::array()))
      parent[c.get<int>()] = static_cast<int>(i);
  auto local = [&](int n) {
    const json& nd = g.doc["nodes"][n];
    std::vector<float> t = nd.value("translation", std::vector<float>{0, 0, 0});
    std::vector<float> q = nd.value("rotation", std::vector<float>{0, 0, 0, 1});
    if (const json* s = g.sampler(n, "translation"))
      t = slice(g.floats((*s)["output"]), size_t(k), 3);
    if (const json* s = g.sampler(n, "rotation")) q = slice(g.floats((*s)["output"]), size_t(k), 4);
    return trs(t, q);
  };
  std::function<Eigen::Matrix4d(int)> world = [&](int n) -> Eigen::Matrix4d {
    const auto it = parent.find(n);
    return it == parent.end() ? local(n) : Eigen::Matrix4d(world(it->second) * local(n));
  };
  std::vector<Eigen::Matrix4d> joint_matrix;
  for (size_t j = 0; j < skin["joints"].size(); ++j) {
    Eigen::Matrix4d inv;
    for (int c = 0; c < 16; ++c) inv(c % 4, c / 4) = ibm[16 * j + static_cast<size_t>(c)];
    joint_matrix.push_back(world(skin["joints"][j].get<int>()) * inv);
  }
  const Eigen::Matrix4d to_z_up = world(g.node_index("gears_root")).inverse();
  const size_t V = pos.size() / 3;
  Points out(static_cast<Eigen::Index>(V), 3);
  for (size_t v = 0; v < V; ++v) {
    Eigen::Vector4d x(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1.0), y = Eigen::Vector4d::Zero();
    for (size_t i = 0; i < 4; ++i) {
      uint16_t j;
      std::memcpy(&j, ids + 2 * (4 * v + i), 2);
      y += wts[4 * v + i] * (joint_matrix[j] * x);
    }
    out.row(static_cast<Eigen::Index>(v)) = (to_z_up * y).head<3>().cast<float>().transpose();
  }
  return out;
}

TEST(GltfExport, ARigPosesAsGltfSkinningDoes) {
  const SkinnedHandTrack rig = make_rig();
  // skin(): frame 0 bends the chain, so it is not the rest bar; the root moves it by 'translation'.
  const Points v5 = rig.skin(5);
  EXPECT_GT((v5 - rig.rest_vertices).rowwise().norm().maxCoeff(), 0.01f);
  // The root joint's vertex (weight 0.5 on joint 0 and 1, at the root) moves with the root alone.
  SkinnedHandTrack still = rig;
  still.rotations.setZero();
  const Points moved = still.skin(3);
  for (Eigen::Index v = 0; v < moved.rows(); ++v)
    EXPECT_LT((moved.row(v) - rig.rest_vertices.row(v) - rig.translation.row(3)).norm(), 1e-6f);

  AnimatedScene s = make_scene();
  s.rigs.push_back(rig);
  const fs::path out = temp_dir() / "rig.glb";
  write_glb(s, out.string());
  const Glb g = read_glb(out);
  ASSERT_EQ(g.doc["skins"].size(), 1u);
  EXPECT_EQ(g.doc["skins"][0]["joints"].size(), 3u);
  // The skinned mesh is a scene root of its own; the joints hang under gears_root.
  const int mesh_node = g.node_index("rig");
  const auto roots = g.doc["scenes"][0]["nodes"].get<std::vector<int>>();
  EXPECT_NE(std::find(roots.begin(), roots.end(), mesh_node), roots.end());
  EXPECT_EQ(g.node("rig")->at("extras")["gears"]["rig"], true);
  for (int k : {0, 5, kFrames - 1}) {
    const Points played = glb_skinned_vertices(g, "rig", k);
    EXPECT_LT((played - rig.skin(k)).rowwise().norm().maxCoeff(), 2e-6f) << "frame " << k;
  }
}

TEST(GltfExport, RejectsABadRig) {
  AnimatedScene s = make_scene();
  auto fails = [&](SkinnedHandTrack r, const std::string& needle) {
    s.rigs = {r};
    try {
      write_glb(s, (temp_dir() / "bad-rig.glb").string());
      ADD_FAILURE() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SkinnedHandTrack r = make_rig();
  r.parents = {-1, 2, 1};
  fails(r, "joint 1 has parent 2");
  r = make_rig();
  r.joint_weights(4, 0) = 0.9f;
  fails(r, "weights of vertex 4");
  r = make_rig();
  r.joint_ids(2, 1) = r.joint_ids(2, 0);
  fails(r, "vertex 2 names joint");
  r = make_rig();
  r.rotations.conservativeResize(kFrames - 1, Eigen::NoChange);
  r.translation.conservativeResize(kFrames - 1, Eigen::NoChange);
  fails(r, "rig 'rig' has 11 frames");
}

}  // namespace
}  // namespace gears
