/// @file
/// @brief Sequence files: round trip, shapes on disk, mesh path resolution, errors.
#include "gears/io/sequence_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "gears/core/error.hpp"
#include "io_test_util.hpp"

using namespace gears;
using gears::test::error_of;
using gears::test::ScratchDir;

namespace {

Sequence make_sequence(int T) {
  Sequence s;
  s.fps = 30.0;
  s.side = "left";
  s.obj_mesh = "meshes/mug.obj";
  s.obj_transl = Points::Random(T, 3);
  s.obj_orient = Points::Random(T, 3);
  s.wrist_pos = Points::Random(T, 3);
  s.wrist_orient = Points::Random(T, 3);
  s.hand_betas = Eigen::VectorXf::Random(10);
  s.hand_orient = Points::Random(T, 3);
  s.hand_pose = MatrixXfR::Random(T, 45);
  s.hand_transl = Points::Random(T, 3);
  s.joints = MatrixXfR::Random(T, 63);
  s.joints_init = MatrixXfR::Random(T, 63);
  s.verts = MatrixXfR::Random(T, 3 * 7);
  return s;
}

}  // namespace

TEST(SequenceIo, RoundTripsEveryKey) {
  ScratchDir dir;
  const Sequence s = make_sequence(5);
  const std::string path = dir.file("clip.npz");
  write_sequence(path, s);
  const Npz z = Npz::load(path);
  EXPECT_EQ(z.shape("joints"), (std::vector<int64_t>{5, 21, 3}));
  EXPECT_EQ(z.shape("verts"), (std::vector<int64_t>{5, 7, 3}));
  EXPECT_EQ(z.str("side"), "left");
  const Sequence r = read_sequence(path);
  EXPECT_EQ(r.fps, 30.0);
  EXPECT_EQ(r.side, "left");
  EXPECT_EQ(r.obj_mesh, "meshes/mug.obj");
  EXPECT_EQ(r.obj_transl, s.obj_transl);
  EXPECT_EQ(r.obj_orient, s.obj_orient);
  EXPECT_EQ(r.wrist_pos, s.wrist_pos);
  EXPECT_EQ(r.wrist_orient, s.wrist_orient);
  EXPECT_EQ(r.hand_betas, s.hand_betas);
  EXPECT_EQ(r.hand_orient, s.hand_orient);
  EXPECT_EQ(r.hand_pose, s.hand_pose);
  EXPECT_EQ(r.hand_transl, s.hand_transl);
  EXPECT_EQ(r.joints, s.joints);
  EXPECT_EQ(r.joints_init, s.joints_init);
  EXPECT_EQ(r.verts, s.verts);
  // joints (T,21,3) on disk keep joint k of frame t at columns 3k..3k+2 in memory.
  EXPECT_EQ(r.joints_at(3).row(20), (s.joints.block<1, 3>(3, 60)));
}

TEST(SequenceIo, InputOnlyWithEmbeddedMesh) {
  ScratchDir dir;
  Sequence s;
  s.obj_verts = Points::Random(4, 3);
  s.obj_faces.resize(2, 3);
  s.obj_faces << 0, 1, 2, 0, 2, 3;
  for (Points* p : {&s.obj_transl, &s.obj_orient, &s.wrist_pos, &s.wrist_orient}) {
    *p = Points::Random(3, 3);
  }
  const std::string path = dir.file("input.npz");
  write_sequence(path, s, false);
  const Sequence r = read_sequence(path);
  EXPECT_TRUE(r.obj_mesh.empty());
  EXPECT_EQ(r.obj_verts, s.obj_verts);
  EXPECT_EQ(r.obj_faces, s.obj_faces);
  EXPECT_FALSE(r.has_hand_pose());
  EXPECT_FALSE(r.has_joints());
  EXPECT_FALSE(Npz::load(path).has("joints"));
}

TEST(SequenceIo, ResolvesTheMeshPath) {
  Sequence s;
  s.obj_mesh = "../objects/mug.obj";
  EXPECT_EQ(resolve_obj_mesh("/data/set/shards/00001/clip.npz", s),
            "/data/set/shards/objects/mug.obj");
  s.obj_mesh = "/abs/mug.obj";
  EXPECT_EQ(resolve_obj_mesh("/data/clip.npz", s), "/abs/mug.obj");
  EXPECT_EQ(relative_mesh_path("/data/set/objects/mug.obj", "/data/set/shards/00001/c.npz"),
            "../../objects/mug.obj");
  s.obj_mesh = relative_mesh_path("/data/set/objects/mug.obj", "/data/set/shards/00001/c.npz");
  EXPECT_EQ(resolve_obj_mesh("/data/set/shards/00001/c.npz", s), "/data/set/objects/mug.obj");
  const std::string rel = resolve_obj_mesh("clip.npz", s);
  EXPECT_TRUE(std::filesystem::path(rel).is_absolute()) << rel;
  s.obj_mesh.clear();
  EXPECT_THROW(resolve_obj_mesh("/data/clip.npz", s), Error);
}

TEST(SequenceIo, ErrorsNameFileKeyAndFix) {
  ScratchDir dir;
  const Sequence good = make_sequence(4);
  const std::string path = dir.file("bad.npz");

  Npz z = sequence_to_npz(good);
  z.remove("wrist_orient");
  z.save(path);
  std::string msg = error_of([&] { read_sequence(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("'wrist_orient'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("add it"), std::string::npos) << msg;

  z = sequence_to_npz(good);
  z.remove("obj_mesh");
  z.save(path);
  msg = error_of([&] { read_sequence(path); });
  EXPECT_NE(msg.find("obj_verts"), std::string::npos) << msg;

  z = sequence_to_npz(good);
  z.set("joints", MatrixXfR::Zero(4, 60).eval(), {4, 20, 3});
  z.save(path);
  msg = error_of([&] { read_sequence(path); });
  EXPECT_NE(msg.find("'joints'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(4,20,3)"), std::string::npos) << msg;

  z = sequence_to_npz(good);
  z.set("obj_transl", Points::Zero(3, 3).eval());  // one frame short
  z.save(path);
  msg = error_of([&] { read_sequence(path); });
  EXPECT_NE(msg.find("'obj_transl'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path), std::string::npos) << msg;

  // A mesh path that leads nowhere names the sequence, the key and what it resolved to.
  write_sequence(path, good);
  msg = error_of([&] { read_sequence_mesh(path, read_sequence(path)); });
  EXPECT_NE(msg.find(path + ": key 'obj_mesh' is 'meshes/mug.obj'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dir.file("meshes/mug.obj") + " does not exist"), std::string::npos) << msg;

  Sequence nan = good;
  nan.wrist_pos(2, 1) = std::numeric_limits<float>::quiet_NaN();
  msg = error_of([&] { write_sequence(path, nan); });
  EXPECT_NE(msg.find("frame 2"), std::string::npos) << msg;
}

TEST(SequenceIo, TheMeshUnitTravelsWithTheSequence) {
  ScratchDir dir;
  // A 10 cm tetrahedron written in millimetres.
  Points v(4, 3);
  v << 0, 0, 0, 100, 0, 0, 0, 100, 0, 0, 0, 100;
  Faces f(4, 3);
  f << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  write_mesh(dir.file("tetra.obj"), v, f);
  Sequence s = make_sequence(3);
  s.obj_mesh = "tetra.obj";

  // Metres are the default and leave no key behind.
  const std::string path = dir.file("clip.npz");
  write_sequence(path, s);
  EXPECT_FALSE(Npz::load(path).has("obj_mesh_unit"));
  EXPECT_EQ(read_sequence(path).obj_mesh_unit, "m");
  EXPECT_FLOAT_EQ(read_sequence_mesh(path, read_sequence(path)).vertices.maxCoeff(), 100.0f);

  s.obj_mesh_unit = "mm";
  write_sequence(path, s);
  const Sequence r = read_sequence(path);
  EXPECT_EQ(r.obj_mesh_unit, "mm");
  EXPECT_FLOAT_EQ(read_sequence_mesh(path, r).vertices.maxCoeff(), 0.1f);

  // An embedded mesh is in metres whatever the unit says about files.
  Sequence e = r;
  e.obj_verts = v;
  e.obj_faces = f;
  EXPECT_FLOAT_EQ(read_sequence_mesh(path, e).vertices.maxCoeff(), 100.0f);

  Npz z = sequence_to_npz(s);
  z.set_string("obj_mesh_unit", "inch");
  z.save(path);
  const std::string msg = error_of([&] { read_sequence(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("'obj_mesh_unit'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'inch'"), std::string::npos) << msg;
}
