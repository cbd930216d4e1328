/// @file
/// @brief Sequence .npz reading and writing (DESIGN §4 keys).
#include "gears/io/sequence_io.hpp"

#include <filesystem>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"

namespace fs = std::filesystem;

namespace gears {

namespace {

void require(const Npz& z, const char* key, const char* what) {
  GEARS_CHECK(z.has(key), z.source(), ": required key '", key, "' is missing (", what,
              "); add it to the sequence file (DESIGN §4)");
}

// A per-frame array of K joints, stored (T,K,3); a flat (T,3K) is accepted as well.
MatrixXfR read_joint_array(const Npz& z, const std::string& key, int64_t k) {
  const std::vector<int64_t>& s = z.shape(key);
  const bool nested = s.size() == 3 && (k < 0 || s[1] == k) && s[2] == 3;
  const bool flat = s.size() == 2 && (k < 0 ? s[1] % 3 == 0 : s[1] == 3 * k);
  GEARS_CHECK(nested || flat, z.source(), ": key '", key, "' has shape ", shape_str(s),
              ", expected ", shape_str({-1, k, 3}), "; store one row per frame");
  return z.matrix(key);
}

}  // namespace

Sequence sequence_from_npz(const Npz& z) {
  require(z, "fps", "frames per second, a scalar such as 30.0");
  require(z, "side", "'right' or 'left'");
  require(z, "wrist_pos", "wrist position per frame, (T,3) metres");
  require(z, "wrist_orient", "wrist orientation per frame, (T,3) axis-angle");
  require(z, "obj_transl", "object translation per frame, (T,3) metres");
  require(z, "obj_orient", "object orientation per frame, (T,3) axis-angle");
  GEARS_CHECK(z.has("obj_mesh") || z.has("obj_verts"), z.source(),
              ": no object mesh: add 'obj_mesh' (mesh path relative to this file) or embed "
              "'obj_verts' (N,3) and 'obj_faces' (M,3)");

  Sequence s;
  s.fps = z.scalar("fps");
  s.side = z.str("side");
  s.wrist_pos = z.points("wrist_pos");
  s.wrist_orient = z.points("wrist_orient");
  s.obj_transl = z.points("obj_transl");
  s.obj_orient = z.points("obj_orient");
  if (z.has("obj_mesh")) s.obj_mesh = z.str("obj_mesh");
  if (z.has("obj_mesh_unit")) s.obj_mesh_unit = z.str("obj_mesh_unit");
  if (z.has("obj_verts")) {
    require(z, "obj_faces", "the triangles of the embedded 'obj_verts', (M,3) int32");
    s.obj_verts = z.points("obj_verts");
    s.obj_faces = z.faces("obj_faces");
    const int n = static_cast<int>(s.obj_verts.rows());
    GEARS_CHECK(
        s.obj_faces.size() == 0 || (s.obj_faces.minCoeff() >= 0 && s.obj_faces.maxCoeff() < n),
        z.source(), ": key 'obj_faces' has indices outside [0, ", n,
        ") of 'obj_verts'; fix the embedded mesh");
  }
  if (z.has("hand_betas")) s.hand_betas = z.vector("hand_betas");
  if (z.has("hand_orient")) s.hand_orient = z.points("hand_orient");
  if (z.has("hand_pose")) s.hand_pose = read_joint_array(z, "hand_pose", 15);
  if (z.has("hand_transl")) s.hand_transl = z.points("hand_transl");
  if (z.has("joints")) s.joints = read_joint_array(z, "joints", kNumJoints);
  if (z.has("joints_init")) s.joints_init = read_joint_array(z, "joints_init", kNumJoints);
  if (z.has("verts")) s.verts = read_joint_array(z, "verts", -1);
  s.validate(z.source());
  return s;
}

Sequence read_sequence(const std::string& path) {
  return sequence_from_npz(Npz::load(path));
}

Npz sequence_to_npz(const Sequence& s) {
  Npz z;
  z.set_scalar("fps", s.fps);
  z.set_string("side", s.side);
  if (!s.obj_mesh.empty()) z.set_string("obj_mesh", s.obj_mesh);
  if (s.obj_mesh_unit != "m") z.set_string("obj_mesh_unit", s.obj_mesh_unit);
  if (s.has_embedded_mesh()) {
    z.set("obj_verts", s.obj_verts);
    z.set("obj_faces", s.obj_faces);
  }
  z.set("obj_transl", s.obj_transl);
  z.set("obj_orient", s.obj_orient);
  z.set("wrist_pos", s.wrist_pos);
  z.set("wrist_orient", s.wrist_orient);
  const int64_t T = s.num_frames();
  if (s.hand_betas.size() > 0) z.set("hand_betas", s.hand_betas);
  if (s.hand_orient.rows() > 0) z.set("hand_orient", s.hand_orient);
  if (s.hand_pose.rows() > 0) z.set("hand_pose", s.hand_pose);
  if (s.hand_transl.rows() > 0) z.set("hand_transl", s.hand_transl);
  if (s.joints.rows() > 0) z.set("joints", s.joints, {T, kNumJoints, 3});
  if (s.joints_init.rows() > 0) z.set("joints_init", s.joints_init, {T, kNumJoints, 3});
  if (s.verts.rows() > 0) {
    GEARS_CHECK(s.verts.cols() % 3 == 0, "sequence: 'verts' has ", s.verts.cols(),
                " columns, expected 3 per vertex");
    z.set("verts", s.verts, {T, s.verts.cols() / 3, 3});
  }
  return z;
}

void write_sequence(const std::string& path, const Sequence& seq, bool compress) {
  seq.validate(path);
  sequence_to_npz(seq).save(path, compress);
}

std::string resolve_obj_mesh(const std::string& sequence_path, const Sequence& seq) {
  GEARS_CHECK(!seq.obj_mesh.empty(), sequence_path,
              ": key 'obj_mesh' is empty (the mesh is embedded as obj_verts/obj_faces)");
  const fs::path mesh(seq.obj_mesh);
  if (mesh.is_absolute()) return mesh.lexically_normal().string();
  const fs::path folder = fs::absolute(fs::path(sequence_path)).parent_path();
  return (folder / mesh).lexically_normal().string();
}

MeshData read_sequence_mesh(const std::string& sequence_path, const Sequence& seq) {
  if (seq.has_embedded_mesh()) return MeshData{seq.obj_verts, seq.obj_faces, {}};
  const std::string mesh = resolve_obj_mesh(sequence_path, seq);
  std::error_code ec;
  GEARS_CHECK(fs::exists(mesh, ec), sequence_path, ": key 'obj_mesh' is '", seq.obj_mesh, "' and ",
              mesh, " does not exist; correct the key (a relative path is read from ",
              "the folder of ", sequence_path, ")");
  GEARS_CHECK(fs::is_regular_file(mesh, ec), sequence_path, ": key 'obj_mesh' is '", seq.obj_mesh,
              "', and ", mesh, " is a folder; name the mesh file");
  return read_mesh(mesh, parse_length_unit(seq.obj_mesh_unit));
}

std::string relative_mesh_path(const std::string& mesh_path, const std::string& sequence_path) {
  const fs::path mesh = fs::absolute(fs::path(mesh_path)).lexically_normal();
  const fs::path folder = fs::absolute(fs::path(sequence_path)).parent_path().lexically_normal();
  const fs::path rel = mesh.lexically_relative(folder);
  return rel.empty() ? mesh.string() : rel.string();
}

}  // namespace gears
