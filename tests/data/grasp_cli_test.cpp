/// @file
/// @brief `gears grasp --kind`: a procedural object's grasps in a static grasp file that
/// make-data reads (the demo scene's path), and the unknown-kind error.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gears/data/make_data.hpp"
#include "gears/io/mesh_io.hpp"

namespace fs = std::filesystem;

namespace gears {
namespace {

int run(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string("OMP_WAIT_POLICY=PASSIVE '") + GEARS_CLI + "' " + args +
                          " > '" + log.string() + "' 2>&1";
  return std::system(cmd.c_str()) >> 8;
}

std::string text(const fs::path& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(GraspCli, ProceduralKindToStaticGraspFile) {
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const fs::path dir = fs::path(GEARS_BINARY_DIR) / "tmp_data_tests" / "grasp_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "ball.npz", log = dir / "log.txt";
  ASSERT_EQ(run("grasp --kind sphere --size 0.07 --count 1 --batch 8 --max-batches 2 "
                "--betas-std 1 -o '" +
                    out.string() + "'",
                log),
            0)
      << text(log);
  const StaticGraspFile f = read_static_grasps(out.string());
  ASSERT_EQ(f.grasps.size(), 1u);
  EXPECT_EQ(f.obj_mesh, "ball.obj");
  EXPECT_EQ(f.object.substr(0, 7), "sphere-");
  EXPECT_GT(f.grasps[0].betas.norm(), 0.1f);
  const MeshData m = read_mesh((dir / f.obj_mesh).string());
  const Vec3 extent = m.vertices.colwise().maxCoeff() - m.vertices.colwise().minCoeff();
  EXPECT_NEAR(extent.maxCoeff(), 0.07f, 0.002f);

  EXPECT_EQ(run("grasp --kind cup -o '" + (dir / "cup.npz").string() + "'", log), 2);
  const std::string err = text(log);
  EXPECT_NE(err.find("'cup'"), std::string::npos) << err;
  EXPECT_NE(err.find("mug"), std::string::npos) << err;
}

TEST(GraspCli, SdfPitchReachesTheOptimisation) {
  // A 12 cm ball: automatic pitch 3.75 mm; 2.5 mm reads another grid, so other grasps.
  if (!fs::exists(GEARS_CLI)) GTEST_SKIP() << "gears CLI not built";
  const fs::path dir = fs::path(GEARS_BINARY_DIR) / "tmp_data_tests" / "grasp_cli_pitch";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path log = dir / "log.txt";
  const std::string args =
      "grasp --kind sphere --size 0.12 --count 1 --batch 8 --max-batches 2 --seed 4 --threads 1 ";
  ASSERT_EQ(run(args + "-o '" + (dir / "auto.npz").string() + "'", log), 0) << text(log);
  ASSERT_EQ(run(args + "--sdf-pitch 0.0025 -o '" + (dir / "fine.npz").string() + "'", log), 0)
      << text(log);
  const std::string printed = text(log);
  EXPECT_NE(printed.find("rejected:"), std::string::npos) << printed;  // the breakdown
  const StaticGraspFile a = read_static_grasps((dir / "auto.npz").string());
  const StaticGraspFile b = read_static_grasps((dir / "fine.npz").string());
  ASSERT_EQ(a.grasps.size(), 1u);
  ASSERT_EQ(b.grasps.size(), 1u);
  EXPECT_GT((a.grasps[0].pose - b.grasps[0].pose).cwiseAbs().maxCoeff(), 1e-4f);
  EXPECT_EQ(run(args + "--sdf-pitch -1 -o '" + (dir / "bad.npz").string() + "'", log), 2);
  EXPECT_NE(text(log).find("--sdf-pitch"), std::string::npos) << text(log);
}

}  // namespace
}  // namespace gears
