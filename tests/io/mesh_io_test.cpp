/// @file
/// @brief Mesh import in every format, unit conversion, repairs, errors, and export.
#include "gears/io/mesh_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <cstring>
#include <filesystem>

#include "gears/core/error.hpp"
#include "io_test_util.hpp"

using namespace gears;
using gears::test::error_of;
using gears::test::ScratchDir;
using gears::test::write_text;

namespace {

constexpr float kH = 0.05f;  // half side of the 10 cm test cube

// The cube's corners: bit i of the index selects +kH on axis i.
Points cube_vertices(float h = kH) {
  Points V(8, 3);
  for (int i = 0; i < 8; ++i) V.row(i) << (i & 1 ? h : -h), (i & 2 ? h : -h), (i & 4 ? h : -h);
  return V;
}
// Six outward quads (0-based) over cube_vertices().
const int kQuads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                          {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
Faces cube_faces() {
  Faces F(12, 3);
  for (int q = 0; q < 6; ++q) {
    F.row(2 * q) << kQuads[q][0], kQuads[q][1], kQuads[q][2];
    F.row(2 * q + 1) << kQuads[q][0], kQuads[q][2], kQuads[q][3];
  }
  return F;
}

std::string cube_obj(float h = kH, const std::string& extra = "") {
  std::ostringstream s;
  s << "mtllib missing.mtl\nusemtl skin\n";
  const Points V = cube_vertices(h);
  for (int i = 0; i < 8; ++i) s << "v " << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  s << extra;
  for (const auto& q : kQuads) {
    s << "f " << q[0] + 1 << ' ' << q[1] + 1 << ' ' << q[2] + 1 << ' ' << q[3] + 1 << '\n';
  }
  return s.str();
}

std::string cube_ply_ascii() {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
       "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  const Points V = cube_vertices();
  for (int i = 0; i < 8; ++i) s << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  for (const auto& q : kQuads)
    s << "4 " << q[0] << ' ' << q[1] << ' ' << q[2] << ' ' << q[3] << '\n';
  return s.str();
}

std::string cube_off() {
  std::ostringstream s;
  s << "OFF\n8 6 0\n";
  const Points V = cube_vertices();
  for (int i = 0; i < 8; ++i) s << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  for (const auto& q : kQuads)
    s << "4 " << q[0] << ' ' << q[1] << ' ' << q[2] << ' ' << q[3] << '\n';
  return s.str();
}

Vec3 face_normal(const Points& V, const Faces& F, int f) {
  const Vec3 a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return (b - a).cross(c - a);
}

std::string cube_stl_ascii() {
  const Points V = cube_vertices();
  const Faces F = cube_faces();
  std::ostringstream s;
  s << "solid cube\n";
  for (int f = 0; f < 12; ++f) {
    const Vec3 n = face_normal(V, F, f).normalized();
    s << " facet normal " << n.x() << ' ' << n.y() << ' ' << n.z() << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      s << "   vertex " << V(F(f, k), 0) << ' ' << V(F(f, k), 1) << ' ' << V(F(f, k), 2) << '\n';
    }
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid cube\n";
  return s.str();
}

template <typename T>
void put(std::string* s, T v) {
  s->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

std::string cube_stl_binary() {
  const Points V = cube_vertices();
  const Faces F = cube_faces();
  std::string s(80, ' ');  // header must not start with "solid"
  put<uint32_t>(&s, 12);
  for (int f = 0; f < 12; ++f) {
    const Vec3 n = face_normal(V, F, f).normalized();
    for (int i = 0; i < 3; ++i) put<float>(&s, n(i));
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) put<float>(&s, V(F(f, k), i));
    }
    put<uint16_t>(&s, 0);
  }
  return s;
}

std::string cube_ply_binary() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\n"
      "property float y\nproperty float z\nelement face 12\n"
      "property list uchar int vertex_indices\nend_header\n";
  const Points V = cube_vertices();
  const Faces F = cube_faces();
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 3; ++k) put<float>(&s, V(i, k));
  }
  for (int f = 0; f < 12; ++f) {
    put<uint8_t>(&s, 3);
    for (int k = 0; k < 3; ++k) put<int32_t>(&s, F(f, k));
  }
  return s;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t n = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(t[(n >> (6 * k)) & 63]);
  }
  if (i + 1 == in.size()) {
    const uint32_t n = uint8_t(in[i]) << 16;
    out += std::string{t[(n >> 18) & 63], t[(n >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const uint32_t n = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += std::string{t[(n >> 18) & 63], t[(n >> 12) & 63], t[(n >> 6) & 63], '='};
  }
  return out;
}

// The cube as two glTF primitives' worth of data in one buffer: 96 bytes of positions, then
// 36 uint32 indices; the node is translated by +1 m in x to check that transforms are applied.
std::string cube_gltf_buffer() {
  std::string b;
  const Points V = cube_vertices();
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 3; ++k) put<float>(&b, V(i, k));
  }
  const Faces F = cube_faces();
  for (int f = 0; f < 12; ++f) {
    for (int k = 0; k < 3; ++k) put<uint32_t>(&b, static_cast<uint32_t>(F(f, k)));
  }
  return b;
}

std::string cube_gltf_json(const std::string& buffer_entry) {
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0,"translation":[1,0,0]}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[)" +
         buffer_entry + R"(],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":96},{"buffer":0,"byteOffset":96,"byteLength":144}],
"accessors":[{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3","min":[-0.05,-0.05,-0.05],"max":[0.05,0.05,0.05]},
{"bufferView":1,"componentType":5125,"count":36,"type":"SCALAR"}]})";
}

std::string cube_glb() {
  const std::string bin = cube_gltf_buffer();  // 240 bytes, already 4-aligned
  std::string json = cube_gltf_json(R"({"byteLength":240})");
  while (json.size() % 4) json.push_back(' ');
  std::string s = "glTF";
  put<uint32_t>(&s, 2);
  put<uint32_t>(&s, static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  put<uint32_t>(&s, static_cast<uint32_t>(json.size()));
  s += "JSON" + json;
  put<uint32_t>(&s, static_cast<uint32_t>(bin.size()));
  s.append("BIN\0", 4);
  return s + bin;
}

double area(const MeshData& m) {
  double a = 0;
  for (int f = 0; f < m.faces.rows(); ++f) a += 0.5 * face_normal(m.vertices, m.faces, f).norm();
  return a;
}

void expect_cube(const MeshData& m, const std::string& what, float dx = 0) {
  SCOPED_TRACE(what);
  ASSERT_EQ(m.vertices.rows(), 8);
  ASSERT_EQ(m.faces.rows(), 12);
  EXPECT_NEAR(area(m), 0.06, 1e-6);
  const Eigen::RowVector3f lo = m.vertices.colwise().minCoeff();
  const Eigen::RowVector3f hi = m.vertices.colwise().maxCoeff();
  EXPECT_NEAR(lo.x(), dx - kH, 1e-6);
  EXPECT_NEAR(hi.x(), dx + kH, 1e-6);
  EXPECT_NEAR(lo.y(), -kH, 1e-6);
  EXPECT_NEAR(hi.z(), kH, 1e-6);
  // Every corner is one of the 8 cube corners, each used by some face.
  for (int v = 0; v < 8; ++v) {
    for (int k = 0; k < 3; ++k) {
      const float c = m.vertices(v, k) - (k == 0 ? dx : 0.0f);
      EXPECT_NEAR(std::abs(c), kH, 1e-6);
    }
  }
  // Outward orientation is kept: the signed volume is +side³.
  double vol = 0;
  for (int f = 0; f < 12; ++f) {
    const Vec3d a = m.vertices.row(m.faces(f, 0)).cast<double>(),
                b = m.vertices.row(m.faces(f, 1)).cast<double>(),
                c = m.vertices.row(m.faces(f, 2)).cast<double>();
    vol += a.dot(b.cross(c)) / 6.0;
  }
  EXPECT_NEAR(vol, 0.001, 1e-8);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
}

}  // namespace

TEST(MeshIo, ReadsEveryFormat) {
  ScratchDir dir;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"cube.obj", cube_obj()},
      {"cube.ply", cube_ply_ascii()},
      {"cube_bin.ply", cube_ply_binary()},
      {"cube.stl", cube_stl_ascii()},
      {"cube_bin.stl", cube_stl_binary()},
      {"cube.off", cube_off()},
  };
  for (const auto& [name, text] : files) {
    write_text(dir.file(name), text);
    expect_cube(read_mesh(dir.file(name)), name);
  }
  write_text(dir.file("cube.gltf"),
             cube_gltf_json(R"({"byteLength":240,"uri":"data:application/octet-stream;base64,)" +
                            base64(cube_gltf_buffer()) + "\"}"));
  expect_cube(read_mesh(dir.file("cube.gltf")), "cube.gltf", 1.0f);
  write_text(dir.file("cube.glb"), cube_glb());
  expect_cube(read_mesh(dir.file("cube.glb")), "cube.glb", 1.0f);
}

TEST(MeshIo, MergesMeshesAndWeldsSeams) {
  ScratchDir dir;
  // Two objects sharing an edge, with UVs that differ across the seam: one surface after welding.
  write_text(dir.file("two.obj"),
             "v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
             "vt 0.5 0.5\no a\nf 1/1 2/2 3/3\no b\nf 1/5 3/5 4/4\n");
  const MeshData m = read_mesh(dir.file("two.obj"));
  EXPECT_EQ(m.vertices.rows(), 4);
  EXPECT_EQ(m.faces.rows(), 2);
  EXPECT_NEAR(area(m), 0.01, 1e-7);
}

TEST(MeshIo, ConvertsUnitsAndWarnsAboutSuspectExtent) {
  ScratchDir dir;
  write_text(dir.file("mm.obj"), cube_obj(50.0f));  // 100 mm cube
  const MeshData mm = read_mesh(dir.file("mm.obj"), LengthUnit::kMillimetre);
  expect_cube(mm, "mm");
  const MeshData cm = read_mesh(dir.file("mm.obj"), LengthUnit::kCentimetre);
  EXPECT_NEAR(cm.vertices.maxCoeff(), 0.5, 1e-6);
  EXPECT_TRUE(cm.warnings.empty());
  const MeshData m = read_mesh(dir.file("mm.obj"));
  EXPECT_NEAR(m.vertices.maxCoeff(), 50.0, 1e-5);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("--unit"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[0].find("mm.obj"), std::string::npos) << m.warnings[0];

  write_text(dir.file("tiny.obj"), cube_obj(0.001f));  // 2 mm
  const MeshData tiny = read_mesh(dir.file("tiny.obj"));
  ASSERT_EQ(tiny.warnings.size(), 1u);
  EXPECT_NE(tiny.warnings[0].find("--unit"), std::string::npos);

  EXPECT_EQ(parse_length_unit("cm"), LengthUnit::kCentimetre);
  EXPECT_EQ(parse_length_unit("mm"), LengthUnit::kMillimetre);
  EXPECT_EQ(parse_length_unit("m"), LengthUnit::kMetre);
  EXPECT_NE(error_of([] { parse_length_unit("inch"); }).find("'inch'"), std::string::npos);
}

TEST(MeshIo, RemovesDegenerateFacesAndUnusedVertices) {
  ScratchDir dir;
  // Vertices 9-11 are collinear (a zero-area face, whose removal leaves them unreferenced);
  // vertex 12 is used by nothing (assimp's OBJ reader drops it already); "f 1 1 2" repeats a
  // vertex.
  write_text(dir.file("dirty.obj"),
             cube_obj(kH, "v 0 0 1\nv 0 0 2\nv 0 0 3\nv 5 5 5\n") + "f 9 10 11\nf 1 1 2\n");
  const MeshData m = read_mesh(dir.file("dirty.obj"));
  EXPECT_EQ(m.faces.rows(), 12);
  EXPECT_EQ(m.vertices.rows(), 8);
  EXPECT_NEAR(area(m), 0.06, 1e-6);
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_NE(m.warnings[0].find("2 degenerate"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[1].find("3 unreferenced"), std::string::npos) << m.warnings[1];
}

TEST(MeshIo, ErrorsNameTheFile) {
  ScratchDir dir;
  auto expect_fails = [&](const std::string& name, const std::string& text, const std::string& part,
                          std::vector<std::string> any_of = {}) {
    const std::string path = dir.file(name);
    if (!text.empty()) write_text(path, text);
    const std::string msg = error_of([&] { read_mesh(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << name << ": " << msg;
    if (!part.empty()) any_of.push_back(part);
    EXPECT_TRUE(std::any_of(any_of.begin(), any_of.end(),
                            [&](const std::string& p) { return msg.find(p) != std::string::npos; }))
        << name << ": " << msg;
  };
  expect_fails("missing.obj", "", "no such file");
  expect_fails("garbage.ply", "ply\nthis is not a mesh\n", "cannot read");
  expect_fails("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "mesh");
  expect_fails("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN");
  expect_fails("inf.ply",
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
               "end_header\ninf 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
               "NaN or Inf");
  expect_fails("range.ply",
               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
               "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
               // assimp's PLY reader may already map the bad index onto a valid vertex, which
               // leaves a degenerate face: either way the only face is unusable and it fails.
               "", {"outside", "degenerate"});
  expect_fails("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "range.obj");
  expect_fails("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "degenerate");
  std::filesystem::create_directories(dir.file("folder.obj"));
  expect_fails("folder.obj", "", "not a file");
}

TEST(MeshIo, AnObjectIsNamedByItsFileOrItsScanFolder) {
  EXPECT_EQ(object_name_of_mesh("data/objects/box-3.obj"), "box-3");
  EXPECT_EQ(object_name_of_mesh("ycb/025_mug/textured.obj"), "025_mug");
  EXPECT_EQ(object_name_of_mesh("/x/YCB/025_mug/google_16k/textured.obj"), "025_mug");
  EXPECT_EQ(object_name_of_mesh("ShapeNet/02876657/1a7ba1/models/model_normalized.obj"), "1a7ba1");
  EXPECT_EQ(object_name_of_mesh("../scans/mesh.ply"), "scans");
}

TEST(MeshIo, WritesObjAndPly) {
  ScratchDir dir;
  Points V = Points::Random(50, 3) * 0.1f;
  Faces F(40, 3);
  for (int f = 0; f < 40; ++f) F.row(f) << f, f + 5, f + 10;
  for (const char* name : {"out.obj", "out.PLY"}) {
    const std::string path = dir.file(name);
    write_mesh(path, V, F);
    const MeshData m = read_mesh(path);
    ASSERT_EQ(m.faces.rows(), F.rows()) << name;
    for (int f = 0; f < F.rows(); ++f) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(m.vertices.row(m.faces(f, k)), V.row(F(f, k))) << name << " face " << f;
      }
    }
  }
  EXPECT_NE(error_of([&] { write_mesh(dir.file("x.stl"), V, F); }).find(".obj or .ply"),
            std::string::npos);
  Faces bad = F;
  bad(3, 1) = 50;
  EXPECT_NE(error_of([&] { write_mesh(dir.file("x.obj"), V, bad); }).find("face 3"),
            std::string::npos);
  V(7, 2) = std::numeric_limits<float>::infinity();
  EXPECT_NE(error_of([&] { write_mesh(dir.file("x.ply"), V, F); }).find("vertex 7"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.ply")));
}

TEST(MeshIo, LoadsTheYcbMug) {
  const std::string path = test::ycb_mesh("025_mug");
  if (path.empty()) GTEST_SKIP() << "YCB data not found under " << test::shared_dir();
  const MeshData m = read_mesh(path);  // its textured.mtl is missing: must still load
  const Eigen::RowVector3f extent =
      m.vertices.colwise().maxCoeff() - m.vertices.colwise().minCoeff();
  EXPECT_GT(extent.maxCoeff(), 0.08f);
  EXPECT_LT(extent.maxCoeff(), 0.16f);
  EXPECT_GT(m.faces.rows(), 10000);
  EXPECT_LE(m.vertices.rows(), 8188);  // welding never adds vertices
  EXPECT_GT(area(m), 0.01);
}
