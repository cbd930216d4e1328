/// @file
/// @brief read_gltf_task: a gears export read back into the task it came from, resampled at
/// another rate, a hand-written .gltf (base64 buffer, cubic spline keys, a scaled object, y up),
/// and the errors that name what to choose.
#include "gears/io/gltf_task.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/io/gltf_export.hpp"
#include "gltf_test_scenes.hpp"
#include "io_test_util.hpp"

namespace gears {
namespace {

constexpr int kFrames = 8;

/// A box that moves and turns about a tilted axis, and a left-hand rig whose root joint (the
/// wrist) turns and moves: what `gears export --rig` writes for a synthesized clip.
AnimatedScene rig_scene() {
  AnimatedScene s;
  s.fps = 30.0;
  const RigidMeshTrack obj = test::moving_box(kFrames, Vec3d(0.1, 0, 0.3), Vec3d(0.01, -0.02, 0));
  s.objects.push_back(obj);
  SkinnedHandTrack rig = test::make_rig(kFrames);
  rig.side = "left";
  s.rigs.push_back(rig);
  return s;
}

double rotation_error(const Vec3& a, const Vec3& b) {
  return geodesic_distance(axis_angle_to_matrix(a.cast<double>()),
                           axis_angle_to_matrix(b.cast<double>()));
}

TEST(GltfTask, AGearsRigReadsBackAsItsTask) {
  test::ScratchDir dir;
  const AnimatedScene scene = rig_scene();
  write_glb(scene, dir.file("clip.glb"));
  const Sequence task = read_gltf_task(dir.file("clip.glb")).task;
  const SkinnedHandTrack& rig = scene.rigs[0];
  ASSERT_EQ(task.num_frames(), kFrames);
  EXPECT_DOUBLE_EQ(task.fps, 30.0);
  EXPECT_EQ(task.side, "left");  // recorded on the rig
  for (int k = 0; k < kFrames; ++k) {
    const Vec3 wrist = rig.rest_joints.row(0).transpose() + rig.translation.row(k).transpose();
    EXPECT_LT((task.wrist_pos.row(k).transpose() - wrist).norm(), 1e-6f) << k;
    EXPECT_LT(rotation_error(task.wrist_orient.row(k), rig.rotations.row(k).head<3>()), 1e-6) << k;
    const RigidTransform& p = scene.objects[0].poses[size_t(k)];
    EXPECT_LT((task.obj_transl.row(k).transpose().cast<double>() - p.t).norm(), 1e-6) << k;
    EXPECT_LT(rotation_error(task.obj_orient.row(k), matrix_to_axis_angle(p.R).cast<float>()), 1e-6)
        << k;
  }
  EXPECT_EQ(task.obj_faces, scene.objects[0].faces);
  EXPECT_LT((task.obj_verts - scene.objects[0].vertices).cwiseAbs().maxCoeff(), 1e-7f);
  EXPECT_TRUE(task.obj_mesh.empty());  // embedded
}

TEST(GltfTask, ResampledTheObjectAndTheWristInterpolateAsTheirKeysSay) {
  test::ScratchDir dir;
  const AnimatedScene scene = rig_scene();
  write_glb(scene, dir.file("linear.glb"));  // LINEAR keys throughout
  GltfExportOptions step;
  step.linear_hands = false;
  write_glb(scene, dir.file("step.glb"), step);  // the rig's keys STEP
  const Sequence at30 = read_gltf_task(dir.file("linear.glb")).task;
  GltfTaskOptions o;
  o.fps = 60.0;
  o.side = "right";
  const Sequence linear = read_gltf_task(dir.file("linear.glb"), o).task;
  const Sequence stepped = read_gltf_task(dir.file("step.glb"), o).task;
  ASSERT_EQ(linear.num_frames(), 2 * kFrames - 1);
  EXPECT_EQ(linear.side, "right");  // the option wins over the rig's record
  auto midpoint = [](const Points& p, int k) -> Vec3 {
    return 0.5f * (p.row(k) + p.row(k + 1)).transpose();
  };
  for (int k = 0; k + 1 < kFrames; ++k) {
    EXPECT_LT((linear.obj_transl.row(2 * k) - at30.obj_transl.row(k)).norm(), 1e-6f);
    EXPECT_LT((linear.obj_transl.row(2 * k + 1).transpose() - midpoint(at30.obj_transl, k)).norm(),
              1e-6f)
        << k;
    const Vec3 half = slerp_axis_angle(at30.obj_orient.row(k).transpose().cast<double>(),
                                       at30.obj_orient.row(k + 1).transpose().cast<double>(), 0.5)
                          .cast<float>();
    EXPECT_LT(rotation_error(linear.obj_orient.row(2 * k + 1), half), 1e-5) << k;
    EXPECT_LT((linear.wrist_pos.row(2 * k + 1).transpose() - midpoint(at30.wrist_pos, k)).norm(),
              1e-6f)
        << k;
    EXPECT_LT((stepped.wrist_pos.row(2 * k + 1) - at30.wrist_pos.row(k)).norm(), 1e-6f) << k;
    EXPECT_LT(rotation_error(stepped.wrist_orient.row(2 * k + 1), at30.wrist_orient.row(k)), 1e-6)
        << k;
  }
}

/// A little-endian buffer of floats and unsigned shorts, as base64 for a data URI.
struct Bytes {
  std::vector<unsigned char> data;
  size_t floats(const std::vector<float>& v) {
    const size_t at = data.size();
    data.resize(at + 4 * v.size());
    std::memcpy(data.data() + at, v.data(), 4 * v.size());
    return at;
  }
  size_t shorts(const std::vector<uint16_t>& v) {
    const size_t at = data.size();
    data.resize(at + 2 * v.size());
    std::memcpy(data.data() + at, v.data(), 2 * v.size());
    data.resize((data.size() + 3) / 4 * 4);  // the next view starts 4-aligned
    return at;
  }
  std::string base64() const {
    const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < data.size(); i += 3) {
      const unsigned n = unsigned(data[i]) << 16 |
                         (i + 1 < data.size() ? unsigned(data[i + 1]) << 8 : 0u) |
                         (i + 2 < data.size() ? unsigned(data[i + 2]) : 0u);
      out += digits[(n >> 18) & 63];
      out += digits[(n >> 12) & 63];
      out += i + 1 < data.size() ? digits[(n >> 6) & 63] : '=';
      out += i + 2 < data.size() ? digits[n & 63] : '=';
    }
    return out;
  }
};

TEST(GltfTask, AHandWrittenGltfWithCubicKeysAndAScaledObject) {
  // glTF's y up: the hand's parent is 1 m up (+y), its wrist turns from no turn to 90° about
  // glTF's y; the box node is scaled by 2 and slides along a cubic spline from x = 0 to 1.
  Bytes b;
  const size_t pos = b.floats({0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0});
  const size_t idx = b.shorts({0, 1, 2});
  const size_t times = b.floats({0, 1});
  // Per key: in-tangent, value, out-tangent.
  const size_t cubic = b.floats({0, 0, 0, 0, 0, 0, 2, 0, 0, /**/ 3, 0, 0, 1, 0, 0, 0, 0, 0});
  const float h = std::sqrt(0.5f);
  const size_t quats = b.floats({0, 0, 0, 1, 0, h, 0, h});
  auto view = [](size_t at, size_t length) {
    return nlohmann::json{{"buffer", 0}, {"byteOffset", at}, {"byteLength", length}};
  };
  nlohmann::json j = {
      {"asset", {{"version", "2.0"}}},
      {"buffers",
       {{{"byteLength", b.data.size()},
         {"uri", "data:application/octet-stream;base64," + b.base64()}}}},
      {"bufferViews",
       {view(pos, 36), view(idx, 6), view(times, 8), view(cubic, 72), view(quats, 32)}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
        {{"bufferView", 3}, {"componentType", 5126}, {"count", 6}, {"type", "VEC3"}},
        {{"bufferView", 4}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}}}},
      {"meshes",
       {{{"name", "tri"}, {"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"nodes",
       {{{"name", "box"}, {"mesh", 0}, {"scale", {2, 2, 2}}},
        {{"name", "arm"}, {"translation", {0, 1, 0}}, {"children", {2}}},
        {{"name", "wrist"}}}},
      {"scenes", {{{"nodes", {0, 1}}}}},
      {"animations",
       {{{"samplers",
          {{{"input", 2}, {"output", 3}, {"interpolation", "CUBICSPLINE"}},
           {{"input", 2}, {"output", 4}}}},
         {"channels",
          {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
           {{"sampler", 1}, {"target", {{"node", 2}, {"path", "rotation"}}}}}}}}}};
  test::ScratchDir dir;
  test::write_text(dir.file("scene.gltf"), j.dump());
  GltfTaskOptions o;
  o.fps = 4.0;
  const Sequence task = read_gltf_task(dir.file("scene.gltf"), o).task;
  ASSERT_EQ(task.num_frames(), 5);  // 0, 0.25, …, 1 s
  EXPECT_EQ(task.side, "right");
  // The scale is baked into the mesh, in the object's frame.
  EXPECT_NEAR(task.obj_verts(1, 0), 0.2f, 1e-7f);
  EXPECT_NEAR(task.obj_verts(2, 1), 0.2f, 1e-7f);
  // Hermite at s = 0.5, dt = 1: ½ v0 + ⅛ out0 + ½ v1 − ⅛ in1 = 0.5 + 0.25 − 0.375 along x.
  EXPECT_NEAR(task.obj_transl(2, 0), 0.375f, 1e-6f);
  EXPECT_NEAR(task.obj_transl(4, 0), 1.0f, 1e-6f);
  EXPECT_NEAR(task.obj_transl.col(1).cwiseAbs().maxCoeff(), 0.0f, 1e-7f);
  // The wrist is 1 m up in gears' z-up world; its frame is glTF's turned into gears' axes.
  for (int k = 0; k < 5; ++k)
    EXPECT_LT((task.wrist_pos.row(k) - Eigen::RowVector3f(0, 0, 1)).norm(), 1e-6f) << k;
  Mat3d C;
  C << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const Mat3d expected = C * axis_angle_to_matrix(Vec3d(0, M_PI / 4, 0));
  EXPECT_LT(
      geodesic_distance(axis_angle_to_matrix(task.wrist_orient.row(2).transpose().cast<double>()),
                        expected),
      1e-6);
  // The same file with the wrist and the object named: the same task.
  o.wrist_node = "wrist";
  o.object_node = "box";
  EXPECT_EQ(read_gltf_task(dir.file("scene.gltf"), o).task.obj_transl, task.obj_transl);
  // The buffer in a file beside the .gltf instead of a data URI: the same task.
  j["buffers"][0]["uri"] = "scene.bin";
  test::write_text(dir.file("beside.gltf"), j.dump());
  test::write_text(dir.file("scene.bin"), std::string(b.data.begin(), b.data.end()));
  EXPECT_EQ(read_gltf_task(dir.file("beside.gltf"), o).task.wrist_orient, task.wrist_orient);
  std::filesystem::remove(dir.file("scene.bin"));
  try {
    read_gltf_task(dir.file("beside.gltf"), o);
    ADD_FAILURE() << "expected an error for the missing buffer file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

std::string error_of(const std::string& path, const GltfTaskOptions& o = {}) {
  try {
    read_gltf_task(path, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(GltfTask, ErrorsNameTheNodesToChooseFrom) {
  test::ScratchDir dir;
  AnimatedScene scene = rig_scene();
  // Two objects: which is the task's?
  scene.objects.push_back(scene.objects[0]);
  scene.objects[1].name = "lid";
  write_glb(scene, dir.file("two.glb"));
  std::string e = error_of(dir.file("two.glb"));
  EXPECT_NE(e.find("'box', 'lid'"), std::string::npos) << e;
  EXPECT_NE(e.find("--object NODE"), std::string::npos) << e;
  GltfTaskOptions o;
  o.object_node = "lid";
  EXPECT_EQ(error_of(dir.file("two.glb"), o), "");
  o.object_node = "cup";
  e = error_of(dir.file("two.glb"), o);
  EXPECT_NE(e.find("no node named 'cup'"), std::string::npos) << e;
  EXPECT_NE(e.find("'lid'"), std::string::npos) << e;  // the nodes it has

  // No rig: nothing says where the wrist is.
  scene = rig_scene();
  scene.rigs.clear();
  write_glb(scene, dir.file("norig.glb"));
  e = error_of(dir.file("norig.glb"));
  EXPECT_NE(e.find("--wrist NODE"), std::string::npos) << e;
  // A hand exported as morph targets (no --rig): export it again as a rig.
  DeformingMeshTrack hand;
  hand.name = "hand";
  hand.faces = test::make_rig().faces;
  hand.vertices = MatrixXfR::Zero(kFrames, 3 * test::make_rig().rest_vertices.rows());
  scene.hands.push_back(hand);
  write_glb(scene, dir.file("morph.glb"));
  e = error_of(dir.file("morph.glb"));
  EXPECT_NE(e.find("gears export --rig"), std::string::npos) << e;

  // One frame: no animation, no motion to read.
  scene = rig_scene();
  scene.objects[0].poses.resize(1);
  scene.rigs[0].rotations.conservativeResize(1, Eigen::NoChange);
  scene.rigs[0].translation.conservativeResize(1, Eigen::NoChange);
  write_glb(scene, dir.file("still.glb"));
  e = error_of(dir.file("still.glb"));
  EXPECT_NE(e.find("no animation"), std::string::npos) << e;

  // Not glTF at all.
  test::write_text(dir.file("x.glb"), "not a glb");
  e = error_of(dir.file("x.glb"));
  EXPECT_NE(e.find("not a binary glTF"), std::string::npos) << e;
}

}  // namespace
}  // namespace gears
