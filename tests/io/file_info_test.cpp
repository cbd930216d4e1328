/// @file
/// @brief Summaries behind `gears info`: kinds, areas, and what each line shows.
#include "gears/io/file_info.hpp"

#include <gtest/gtest.h>

#include "gears/core/error.hpp"
#include "gears/io/gltf_export.hpp"
#include "gears/io/npz.hpp"
#include "io_test_util.hpp"

using namespace gears;

TEST(FileInfo, KindsAreaAndSummaries) {
  EXPECT_EQ(file_kind("a/b.NPZ"), FileKind::kNpz);
  EXPECT_EQ(file_kind("x.npy"), FileKind::kNpy);
  EXPECT_EQ(file_kind("m.glb"), FileKind::kMesh);
  EXPECT_EQ(file_kind("scan.STL"), FileKind::kMesh);
  EXPECT_EQ(file_kind("scan.stl.bak"), FileKind::kUnknown);
  EXPECT_EQ(file_kind("c.json"), FileKind::kJson);
  EXPECT_EQ(file_kind("x.txt"), FileKind::kUnknown);

  // A right triangle with legs 3 and 4 (area 6) and a unit square (area 1).
  Points V(7, 3);
  V << 0, 0, 0, 3, 0, 0, 0, 4, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1;
  Faces F(3, 3);
  F << 0, 1, 2, 3, 4, 5, 3, 5, 6;
  EXPECT_NEAR(surface_area(V, F), 7.0, 1e-12);

  gears::test::ScratchDir dir;
  Npz z;
  z.set_string("side", "left");
  z.set_scalar("fps", 30);
  z.set("joints", MatrixXfR::Zero(4, 63).eval(), {4, 21, 3});
  const std::string path = dir.file("s.npz");
  z.save(path);
  const std::string text = describe_npz(path);
  EXPECT_NE(text.find("3 keys"), std::string::npos) << text;
  EXPECT_NE(text.find("side    <U4       ()              'left'"), std::string::npos) << text;
  EXPECT_NE(text.find("fps     float64   ()              30\n"), std::string::npos) << text;
  EXPECT_NE(text.find("joints  float32   (4,21,3)\n"), std::string::npos) << text;

  MeshData m;
  m.vertices = V;
  m.faces = F;
  m.warnings.push_back("w1");
  const std::string mesh = describe_mesh("t.obj", m);
  EXPECT_NE(mesh.find("vertices  7\n"), std::string::npos) << mesh;
  EXPECT_NE(mesh.find("extent    3 x 4 x 1 m"), std::string::npos) << mesh;
  EXPECT_NE(mesh.find("area      7 m^2"), std::string::npos) << mesh;
  EXPECT_NE(mesh.find("warning   w1"), std::string::npos) << mesh;
}

TEST(FileInfo, SummarisesAGearsAnimation) {
  // Three frames: a triangle object, a triangle hand stored per frame, the same triangle as a
  // one-joint rig, two markers and a figure that peaks at frame 1.
  Points tri(3, 3);
  tri << 0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0;
  Faces f(1, 3);
  f << 0, 1, 2;
  AnimatedScene s;
  RigidMeshTrack obj;
  obj.name = "mug";
  obj.vertices = tri;
  obj.faces = f;
  obj.poses.assign(3, RigidTransform());
  s.objects.push_back(obj);
  DeformingMeshTrack hand;
  hand.name = "synthesized";
  hand.faces = f;
  hand.vertices = Eigen::Map<const Eigen::RowVectorXf>(tri.data(), 9).replicate(3, 1);
  s.hands.push_back(hand);
  SkinnedHandTrack rig;
  rig.name = "rigged";
  rig.rest_vertices = tri;
  rig.faces = f;
  rig.rest_joints = Points::Zero(1, 3);
  rig.parents = {-1};
  rig.joint_ids = SkinnedHandTrack::Influences::Zero(3, 4);
  rig.joint_weights = SkinnedHandTrack::InfluenceWeights::Zero(3, 4);
  rig.joint_weights.col(0).setOnes();
  rig.rotations = MatrixXfR::Zero(3, 3);
  rig.translation = Points::Zero(3, 3);
  s.rigs.push_back(rig);
  PointTrack mk;
  mk.name = "joints";
  mk.points = MatrixXfR::Zero(3, 6);
  s.markers.push_back(mk);
  s.figures["penetration depth (mm)"] = {0.5, 2.5, 1.0};

  gears::test::ScratchDir dir;
  const std::string path = dir.file("clip.glb");
  write_glb(s, path);
  const std::string text = describe_gears_glb(path);
  EXPECT_NE(text.find("gears animation (binary glTF, "), std::string::npos) << text;
  EXPECT_NE(text.find("3 frames at 30 fps (0.0666667 s)"), std::string::npos) << text;
  EXPECT_NE(text.find("  object   mug: 3 vertices\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  hand     synthesized: 3 vertices, a morph target per frame\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  hand     rigged: a rig of 1 joints, 3 vertices\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("  markers  joints: 2 points\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  figure   penetration depth (mm): largest 2.5 at frame 1\n"),
            std::string::npos)
      << text;

  // A .glb gears did not write has no summary of this kind; a file that is no glTF is refused.
  std::string bytes = gears::test::read_text(path);
  const std::size_t at = bytes.find("\"gears\":{\"figures\"");
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 7, "\"other\"");
  gears::test::write_text(dir.file("plain.glb"), bytes);
  EXPECT_EQ(describe_gears_glb(dir.file("plain.glb")), "");
  gears::test::write_text(dir.file("text.glb"), "not a glTF at all, just some text here");
  EXPECT_THROW(describe_gears_glb(dir.file("text.glb")), Error);
}
