/// @file
/// @brief The README's first command, scripts/demo, end to end on the built CLI: the shipped
/// grasp becomes a clip, the shipped model synthesizes the hand, and what it writes holds up;
/// `synthesize --glb` on the same scene; the scene's mesh in millimetres with `--unit mm`
/// (synthesize and bench).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "gears/io/sequence_io.hpp"

#include "io/io_test_util.hpp"

namespace fs = std::filesystem;

namespace {

/// Largest distance (m) between the joints of two sequences of the same length.
float max_joint_gap(const gears::Sequence& a, const gears::Sequence& b) {
  return (a.joints - b.joints).cwiseAbs().maxCoeff();
}

TEST(Demo, SynthesizesTheShippedSceneAndReportsIt) {
  const fs::path src(GEARS_SOURCE_DIR);
  if (!fs::exists(src / "assets" / "models" / "gears-cpu-small.ckpt"))
    GTEST_SKIP() << "no shipped model";
  const gears::test::ScratchDir dir;
  const fs::path out = dir.path() / "demo";
  // No picture here: the viewer test covers rendering, and Chromium would double the time.
  const gears::test::CliRun run = gears::test::run_captured(
      dir, "GEARS_DEMO_NO_BUILD=1 GEARS_DEMO_NO_PICTURE=1 GEARS_CLI='" + std::string(GEARS_CLI) +
               "' GEARS_DEMO_OUT='" + out.string() + "' '" + (src / "scripts" / "demo").string() +
               "'");
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  for (const char* f : {"synthesized.npz", "demo.glb", "eval/report.md", "mug_grasp.obj"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NE(run.out.find("demo: hand motion"), std::string::npos) << run.out;

  // The shipped grasp, not a new one, made the scene.
  EXPECT_EQ(gears::test::read_text(out / "mug_grasp.npz"),
            gears::test::read_text(src / "assets" / "demo" / "mug_grasp.npz"));
  // The clip's own hand is the scene's ground truth, and the model's hand is near it (the
  // relaxed hand is ~15 mm off on such clips; a broken model lands far from the README's
  // 9.6 mm).
  const auto report = nlohmann::json::parse(gears::test::read_text(out / "eval" / "report.json"));
  double mpjpe = NAN;
  for (const auto& row : report.at("overall"))
    if (row.at("method") == "gears") mpjpe = row.at("mpjpe_mm").get<double>();
  EXPECT_GT(mpjpe, 1.0);
  EXPECT_LT(mpjpe, 12.0);

  // `synthesize --glb` writes what `export` makes of the same output, byte for byte.
  fs::path scene;
  for (const auto& e : fs::recursive_directory_iterator(out / "scene" / "shards"))
    if (e.path().extension() == ".npz") scene = e.path();
  ASSERT_FALSE(scene.empty());
  const std::string cli = "'" + std::string(GEARS_CLI) + "' ";
  const gears::test::CliRun with_glb = gears::test::run_captured(
      dir, cli + "synthesize '" + scene.string() + "' -o '" + dir.file("again.npz") + "' --glb '" +
               dir.file("again.glb") + "'");
  ASSERT_EQ(with_glb.code, 0) << with_glb.err;
  const gears::test::CliRun exported = gears::test::run_captured(
      dir, cli + "export '" + dir.file("again.npz") + "' -o '" + dir.file("exported.glb") + "'");
  ASSERT_EQ(exported.code, 0) << exported.err;
  EXPECT_EQ(gears::test::read_text(dir.file("again.glb")),
            gears::test::read_text(dir.file("exported.glb")));
  const gears::test::CliRun not_glb = gears::test::run_captured(
      dir, cli + "synthesize '" + scene.string() + "' -o '" + dir.file("x.npz") + "' --glb '" +
               dir.file("x.gltf") + "'");
  EXPECT_NE(not_glb.code, 0);
  EXPECT_NE(not_glb.err.find(".glb"), std::string::npos) << not_glb.err;

  // The same mug written in millimetres: with --unit mm the hand is the same, the output keeps
  // the unit for export; read as metres it is a 100 m object out of reach, and a warning says
  // which option to give.
  gears::test::write_scaled_obj(out / "mug_grasp.obj", dir.file("mug_mm.obj"), 1000.0);
  const gears::Sequence in_m = gears::read_sequence(dir.file("again.npz"));
  const gears::test::CliRun mm = gears::test::run_captured(
      dir, cli + "synthesize '" + scene.string() + "' --mesh '" + dir.file("mug_mm.obj") +
               "' --unit mm -o '" + dir.file("mm.npz") + "' --glb '" + dir.file("mm.glb") + "'");
  ASSERT_EQ(mm.code, 0) << mm.err;
  const gears::Sequence in_mm = gears::read_sequence(dir.file("mm.npz"));
  EXPECT_EQ(in_mm.obj_mesh_unit, "mm");
  EXPECT_EQ(in_mm.obj_mesh, "mug_mm.obj");
  EXPECT_LT(max_joint_gap(in_mm, in_m), 1e-3f);
  const gears::test::CliRun mm_export = gears::test::run_captured(
      dir, cli + "export '" + dir.file("mm.npz") + "' -o '" + dir.file("mm2.glb") + "'");
  ASSERT_EQ(mm_export.code, 0) << mm_export.err;
  EXPECT_EQ(mm_export.err.find("m across"), std::string::npos) << mm_export.err;

  const gears::test::CliRun as_m = gears::test::run_captured(
      dir, cli + "synthesize '" + scene.string() + "' --mesh '" + dir.file("mug_mm.obj") +
               "' --no-fit -o '" + dir.file("as_m.npz") + "'");
  ASSERT_EQ(as_m.code, 0) << as_m.err;
  EXPECT_NE(as_m.err.find("--unit cm or mm of gears grasp, make-data, synthesize"),
            std::string::npos)
      << as_m.err;
  EXPECT_GT(max_joint_gap(gears::read_sequence(dir.file("as_m.npz")), in_m), 5e-3f);
  // bench reads the task's mesh as synthesize does: --unit mm, no warning of a 100 m object.
  const gears::test::CliRun bench_mm = gears::test::run_captured(
      dir, cli + "bench '" + scene.string() + "' --mesh '" + dir.file("mug_mm.obj") +
               "' --unit mm --cases synthesis --repeat 1 --json '" + dir.file("bench.json") + "'");
  ASSERT_EQ(bench_mm.code, 0) << bench_mm.err;
  EXPECT_EQ(bench_mm.err.find("m across"), std::string::npos) << bench_mm.err;
  const gears::test::CliRun bench_m = gears::test::run_captured(
      dir, cli + "bench '" + scene.string() + "' --mesh '" + dir.file("mug_mm.obj") +
               "' --cases synthesis --repeat 1 --json '" + dir.file("bench.json") + "'");
  EXPECT_NE(bench_m.err.find("synthesize, bench, export"), std::string::npos) << bench_m.err;
  const gears::test::CliRun bad_unit = gears::test::run_captured(
      dir, cli + "synthesize '" + scene.string() + "' --unit inch -o '" + dir.file("x.npz") + "'");
  EXPECT_EQ(bad_unit.code, 2) << bad_unit.err;
  EXPECT_NE(bad_unit.err.find("--unit"), std::string::npos) << bad_unit.err;
}

}  // namespace
