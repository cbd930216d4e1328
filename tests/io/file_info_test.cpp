/// @file
/// @brief Summaries behind `gears info`: kinds, areas, and what each line shows.
#include "gears/io/file_info.hpp"

#include <gtest/gtest.h>

#include "gears/io/npz.hpp"
#include "io_test_util.hpp"

using namespace gears;

TEST(FileInfo, KindsAreaAndSummaries) {
  EXPECT_EQ(file_kind("a/b.NPZ"), FileKind::kNpz);
  EXPECT_EQ(file_kind("x.npy"), FileKind::kNpy);
  EXPECT_EQ(file_kind("m.glb"), FileKind::kMesh);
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
