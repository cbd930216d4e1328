/// @file
/// @brief `gears grasp --kind`: a procedural object's grasps in a static grasp file that
/// make-data reads (the demo scene's path), a mesh in millimetres, and the unknown-kind error.
#include <gtest/gtest.h>

#include <filesystem>

#include "gears/data/make_data.hpp"
#include "gears/io/mesh_io.hpp"
#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace gears {
namespace {

TEST(GraspCli, ProceduralKindToStaticGraspFile) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const test::ScratchDir dir;
  const fs::path out = dir.path() / "ball.npz";
  const test::CliRun made =
      test::run_gears_cli(dir,
                          "grasp --kind sphere --size 0.07 --count 1 --batch 8 --max-batches 2 "
                          "--betas-std 1 -o '" +
                              out.string() + "'");
  ASSERT_EQ(made.code, 0) << made.err;
  const StaticGraspFile f = read_static_grasps(out.string());
  ASSERT_EQ(f.grasps.size(), 1u);
  EXPECT_EQ(f.obj_mesh, "ball.obj");
  EXPECT_EQ(f.object.substr(0, 7), "sphere-");
  EXPECT_GT(f.grasps[0].betas.norm(), 0.1f);
  const MeshData m = read_mesh((dir.path() / f.obj_mesh).string());
  const Vec3 extent = m.vertices.colwise().maxCoeff() - m.vertices.colwise().minCoeff();
  EXPECT_NEAR(extent.maxCoeff(), 0.07f, 0.002f);

  // --count 0: the same object's mesh alone, byte for byte, and no grasp file.
  const test::CliRun mesh_only = test::run_gears_cli(
      dir, "grasp --kind sphere --size 0.07 --count 0 -o '" + dir.file("alone.npz") + "'");
  ASSERT_EQ(mesh_only.code, 0) << mesh_only.err;
  EXPECT_FALSE(fs::exists(dir.path() / "alone.npz"));
  EXPECT_EQ(test::read_text(dir.file("alone.obj")), test::read_text(dir.file("ball.obj")));
  const test::CliRun nothing = test::run_gears_cli(
      dir, "grasp '" + dir.file("ball.obj") + "' --count 0 -o '" + dir.file("none.npz") + "'");
  EXPECT_EQ(nothing.code, 2);
  EXPECT_NE(nothing.err.find("--count 0"), std::string::npos) << nothing.err;

  const test::CliRun cup =
      test::run_gears_cli(dir, "grasp --kind cup -o '" + dir.file("cup.npz") + "'");
  EXPECT_EQ(cup.code, 2);
  EXPECT_NE(cup.err.find("'cup'"), std::string::npos) << cup.err;
  EXPECT_NE(cup.err.find("mug"), std::string::npos) << cup.err;
}

TEST(GraspCli, SdfPitchReachesTheOptimisation) {
  // A 12 cm ball: the automatic pitch is 2.5 mm; 3.75 mm (the old rule's for this ball) reads
  // another grid, so other grasps, and 0.0025 is the automatic grid itself, so the same grasp.
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const test::ScratchDir dir;
  const std::string args =
      "grasp --kind sphere --size 0.12 --count 1 --batch 8 --max-batches 2 --seed 4 --threads 1 ";
  const test::CliRun automatic =
      test::run_gears_cli(dir, args + "-o '" + dir.file("auto.npz") + "'");
  ASSERT_EQ(automatic.code, 0) << automatic.err;
  const test::CliRun coarser =
      test::run_gears_cli(dir, args + "--sdf-pitch 0.00375 -o '" + dir.file("coarse.npz") + "'");
  ASSERT_EQ(coarser.code, 0) << coarser.err;
  EXPECT_NE((coarser.out + coarser.err).find("rejected:"), std::string::npos)
      << coarser.out << coarser.err;  // the breakdown
  const test::CliRun same =
      test::run_gears_cli(dir, args + "--sdf-pitch 0.0025 -o '" + dir.file("same.npz") + "'");
  ASSERT_EQ(same.code, 0) << same.err;
  const StaticGraspFile a = read_static_grasps(dir.file("auto.npz"));
  const StaticGraspFile b = read_static_grasps(dir.file("coarse.npz"));
  const StaticGraspFile c = read_static_grasps(dir.file("same.npz"));
  ASSERT_EQ(a.grasps.size(), 1u);
  ASSERT_EQ(b.grasps.size(), 1u);
  ASSERT_EQ(c.grasps.size(), 1u);
  EXPECT_GT((a.grasps[0].pose - b.grasps[0].pose).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_EQ(a.grasps[0].pose, c.grasps[0].pose);
  const test::CliRun bad =
      test::run_gears_cli(dir, args + "--sdf-pitch -1 -o '" + dir.file("bad.npz") + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--sdf-pitch"), std::string::npos) << bad.err;
}

TEST(GraspCli, AMeshInMillimetresKeepsItsUnitIntoMakeData) {
  // A 7 cm ball written in mm: the grasp file records the unit, and make-data, given no --unit,
  // reads the mesh in it, so the dataset's object is 7 cm across again.
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const test::ScratchDir dir;
  ASSERT_EQ(test::run_gears_cli(
                dir, "grasp --kind sphere --size 0.07 --count 0 -o '" + dir.file("ball.npz") + "'")
                .code,
            0);
  test::write_scaled_obj(dir.file("ball.obj"), dir.file("ball_mm.obj"), 1000.0);
  const test::CliRun made = test::run_gears_cli(
      dir, "grasp '" + dir.file("ball_mm.obj") +
               "' --unit mm --count 1 --batch 8 --max-batches 2 --betas-std 1 -o '" +
               dir.file("mm.npz") + "'");
  ASSERT_EQ(made.code, 0) << made.err;
  const StaticGraspFile f = read_static_grasps(dir.file("mm.npz"));
  EXPECT_EQ(f.obj_mesh, "ball_mm.obj");
  EXPECT_EQ(f.obj_mesh_unit, "mm");
  const test::CliRun data =
      test::run_gears_cli(dir, "make-data -o '" + dir.file("data") + "' --static-grasps '" +
                                   dir.file("mm.npz") + "' --no-left --seed 7");
  ASSERT_EQ(data.code, 0) << data.err;
  EXPECT_EQ(data.err.find("m across"), std::string::npos) << data.err;
  int objects = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "data" / "objects")) {
    const MeshData m = read_mesh(e.path().string());
    const Vec3 extent = m.vertices.colwise().maxCoeff() - m.vertices.colwise().minCoeff();
    EXPECT_NEAR(extent.maxCoeff(), 0.07f, 0.002f) << e.path();
    ++objects;
  }
  EXPECT_GE(objects, 1);
}

}  // namespace
}  // namespace gears
