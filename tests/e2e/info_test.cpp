/// @file
/// @brief `gears info` end to end: summaries of files the test writes, and exit codes.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "io/io_test_util.hpp"

namespace {

using gears::test::CliRun;

class InfoTest : public ::testing::Test {
 protected:
  std::string file(const std::string& name) const { return m_dir.file(name); }
  void write(const std::string& name, const std::string& bytes) const {
    gears::test::write_text(file(name), bytes);
  }
  CliRun gears(const std::string& args) const { return gears::test::run_gears_cli(m_dir, args); }

  gears::test::ScratchDir m_dir;
};

// A cube of side 2h as an OBJ with quads.
std::string cube_obj(float h) {
  std::ostringstream s;
  for (int i = 0; i < 8; ++i) {
    s << "v " << (i & 1 ? h : -h) << ' ' << (i & 2 ? h : -h) << ' ' << (i & 4 ? h : -h) << '\n';
  }
  s << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  return s.str();
}

// A float32 .npy of shape (2,) written byte by byte, as numpy's format 1.0 lays it out.
std::string small_npy() {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }";
  header.append(128 - 10 - header.size() - 1, ' ');  // data starts 64-byte aligned
  header.push_back('\n');
  std::string s = "\x93NUMPY";
  s += std::string("\x01\x00", 2);
  s.push_back(static_cast<char>(header.size()));
  s.push_back('\0');
  s += header;
  const float v[2] = {1.5f, -2.0f};
  s.append(reinterpret_cast<const char*>(v), sizeof(v));
  return s;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST_F(InfoTest, SummarisesAMesh) {
  write("cube.obj", cube_obj(0.05f));
  const CliRun r = gears("info '" + file("cube.obj") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "vertices  8\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "faces     12\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "extent    0.1 x 0.1 x 0.1 m")) << r.out;
  EXPECT_TRUE(contains(r.out, "area      0.06 m^2")) << r.out;
  EXPECT_FALSE(contains(r.out, "warning")) << r.out;
  EXPECT_TRUE(contains(r.out, "edges     0 open, 0 non-manifold, 0 with flipped orientation\n"))
      << r.out;
  EXPECT_TRUE(contains(r.out, "closed    yes, volume 1000 cm^3\n")) << r.out;

  // Without its last quad the cube is open: 4 edges have one face, and no volume is given.
  std::string open_cube = cube_obj(0.05f);
  open_cube.resize(open_cube.rfind("f 2 4 8 6"));
  write("open.obj", open_cube);
  const CliRun open = gears("info '" + file("open.obj") + "'");
  ASSERT_EQ(open.code, 0) << open.err;
  EXPECT_TRUE(contains(open.out, "edges     4 open, 0 non-manifold")) << open.out;
  EXPECT_TRUE(contains(open.out, "closed    no:")) << open.out;
  EXPECT_FALSE(contains(open.out, "cm^3")) << open.out;

  write("mm.obj", cube_obj(50.0f));
  const CliRun mm = gears("info --unit mm '" + file("mm.obj") + "'");
  ASSERT_EQ(mm.code, 0) << mm.err;
  EXPECT_TRUE(contains(mm.out, "extent    0.1 x 0.1 x 0.1 m")) << mm.out;

  // What reading a mesh warns of is in the summary, once: not logged on stderr as well.
  write("degenerate.obj", cube_obj(0.05f) + "f 1 1 2\n");
  const CliRun deg = gears("info '" + file("degenerate.obj") + "'");
  ASSERT_EQ(deg.code, 0) << deg.err;
  EXPECT_TRUE(contains(deg.out, "removed 1 degenerate faces")) << deg.out;
  EXPECT_FALSE(contains(deg.err, "degenerate")) << deg.err;
}

TEST_F(InfoTest, SummarisesTheShippedCheckpoint) {
  const std::string ckpt = std::string(GEARS_SOURCE_DIR) + "/assets/models/gears-cpu-small.ckpt";
  const CliRun r = gears("info '" + ckpt + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, ": gears checkpoint, config 'cpu-small', ")) << r.out;
  EXPECT_TRUE(contains(r.out, "\n  sensors.local.radius  0.025\n")) << r.out;  // DESIGN §5's r
  EXPECT_TRUE(contains(r.out, "\n  train.disp_loss  \"distance\"\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "\n  val_mpjpe_mm  ")) << r.out;

  // A training run's folder: its checkpoints, best first.
  const std::string run = file("run");
  std::filesystem::create_directories(run);
  std::filesystem::copy_file(ckpt, run + "/last.ckpt");
  const CliRun last = gears("info '" + run + "'");
  ASSERT_EQ(last.code, 0) << last.err;
  EXPECT_TRUE(contains(last.out, run + "/last.ckpt: gears checkpoint")) << last.out;
  std::filesystem::copy_file(ckpt, run + "/best.ckpt");
  const std::string both = gears("info '" + run + "'").out;
  EXPECT_LT(both.find("/best.ckpt: gears"), both.find("/last.ckpt: gears")) << both;
  EXPECT_NE(both.find("/last.ckpt: gears"), std::string::npos) << both;
}

TEST_F(InfoTest, SummarisesArrays) {
  write("a.npy", small_npy());
  const CliRun npy = gears("info '" + file("a.npy") + "'");
  ASSERT_EQ(npy.code, 0) << npy.err;
  EXPECT_TRUE(contains(npy.out, "float32")) << npy.out;
  EXPECT_TRUE(contains(npy.out, "(2,)")) << npy.out;
  EXPECT_TRUE(contains(npy.out, "[1.5, -2]")) << npy.out;

  if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 has no numpy";
  }
  const std::string npz = file("seq.npz");
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"import numpy as np; np.savez_compressed('" + npz +
                         "', fps=30.0, side=np.array('right'), "
                         "joints=np.zeros((10, 21, 3), np.float32))\"")
                            .c_str()),
            0);
  const CliRun r = gears("info '" + npz + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "3 keys")) << r.out;
  EXPECT_TRUE(contains(r.out, "'right'")) << r.out;
  EXPECT_TRUE(contains(r.out, "float32   (10,21,3)")) << r.out;
  EXPECT_TRUE(contains(r.out, "float64   ()")) << r.out;
}

TEST_F(InfoTest, BadFilesGiveOneErrorLineAndExitCode2) {
  write("junk.npz", "not a zip");
  write("junk.obj", "nonsense");
  write("junk.ckpt", "not a zip");
  std::filesystem::create_directories(file("empty"));
  // Two bad files cover the npz and mesh readers, the io tests the other error cases; the
  // checkpoint reader and the folder check are the CLI's own.
  for (const std::string name : {"junk.npz", "junk.obj", "junk.ckpt", "empty"}) {
    const CliRun r = gears("info '" + file(name) + "'");
    EXPECT_EQ(r.code, 2) << name << ": " << r.out << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << name << ": " << r.err;
    EXPECT_TRUE(contains(r.err, name)) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}
