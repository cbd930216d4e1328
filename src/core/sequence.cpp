/// @file
/// @brief Sequence accessors and validation.
#include "gears/core/sequence.hpp"

#include <cmath>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"

namespace gears {

Points Sequence::joints_at(int t) const {
  GEARS_CHECK(t >= 0 && t < joints.rows(), "frame ", t, " out of range: the sequence has ",
              joints.rows(), " frames of joints");
  Points J(kNumJoints, 3);
  for (int k = 0; k < kNumJoints; ++k) J.row(k) = joints.block<1, 3>(t, 3 * k);
  return J;
}

void Sequence::set_joints_at(int t, const Points& j21) {
  if (joints.rows() == 0) joints = MatrixXfR::Zero(num_frames(), 3 * kNumJoints);
  GEARS_CHECK(t >= 0 && t < joints.rows(), "frame ", t, " out of range");
  for (int k = 0; k < kNumJoints; ++k) joints.block<1, 3>(t, 3 * k) = j21.row(k);
}

namespace {

template <typename M>
void check_rows(const M& m, int T, const std::string& where, const char* key, bool optional) {
  if (optional && m.rows() == 0) return;
  GEARS_CHECK(m.rows() == T, where, ": key '", key, "' has ", m.rows(),
              " frames but 'wrist_pos' has ", T, "; every per-frame key needs one row per frame");
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    GEARS_CHECK(m.row(r).allFinite(), where, ": key '", key, "' has a NaN or Inf at frame ", r,
                "; fix or drop that frame");
  }
}

/// Positions (metres) must also stay within ±kMaxSceneCoordinate.
template <typename M>
void check_positions(const M& m, const std::string& where, const char* key) {
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Eigen::Index c = 0;
    m.row(r).cwiseAbs().maxCoeff(&c);
    const double v = m(r, c);
    GEARS_CHECK(std::abs(v) <= kMaxSceneCoordinate, where, ": key '", key, "' has a coordinate of ",
                v, " m at frame ", r, "; positions are metres, within ±", kMaxSceneCoordinate,
                " m of the origin (was the scene written in another unit?)");
  }
}

}  // namespace

bool is_plausible_position(const Vec3d& p) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxSceneCoordinate;
}

void Sequence::validate(const std::string& where) const {
  const int T = num_frames();
  GEARS_CHECK(T > 0, where, ": key 'wrist_pos' is empty; a sequence needs at least one frame");
  GEARS_CHECK(fps > 0, where, ": key 'fps' must be positive, got ", fps);
  GEARS_CHECK(side == "right" || side == "left", where,
              ": key 'side' must be 'right' or 'left', got '", side, "'");
  check_rows(wrist_pos, T, where, "wrist_pos", false);
  check_rows(wrist_orient, T, where, "wrist_orient", false);
  check_rows(obj_transl, T, where, "obj_transl", false);
  check_rows(obj_orient, T, where, "obj_orient", false);
  check_rows(hand_orient, T, where, "hand_orient", true);
  check_rows(hand_pose, T, where, "hand_pose", true);
  check_rows(hand_transl, T, where, "hand_transl", true);
  check_rows(joints, T, where, "joints", true);
  check_rows(joints_init, T, where, "joints_init", true);
  check_rows(verts, T, where, "verts", true);
  // After the finiteness checks above, which name a NaN as such.
  check_positions(wrist_pos, where, "wrist_pos");
  check_positions(obj_transl, where, "obj_transl");
  check_positions(hand_transl, where, "hand_transl");
  check_positions(joints, where, "joints");
  check_positions(joints_init, where, "joints_init");
  check_positions(verts, where, "verts");
  GEARS_CHECK(hand_pose.rows() == 0 || hand_pose.cols() == 45, where,
              ": key 'hand_pose' must have 45 columns (15 joints × axis-angle), got ",
              hand_pose.cols());
  GEARS_CHECK(joints.rows() == 0 || joints.cols() == 3 * kNumJoints, where,
              ": key 'joints' must be (T,21,3)");
  GEARS_CHECK(
      !obj_mesh.empty() || obj_verts.rows() > 0, where,
      ": no object mesh: set 'obj_mesh' to a mesh path or embed 'obj_verts' and 'obj_faces'");
  GEARS_CHECK(is_mesh_unit(obj_mesh_unit), where,
              ": key 'obj_mesh_unit' must be 'm', 'cm' or 'mm' (the unit of the obj_mesh file), "
              "got '",
              obj_mesh_unit, "'");
  GEARS_CHECK(obj_verts.rows() == 0 || obj_faces.rows() > 0, where,
              ": key 'obj_verts' is present but 'obj_faces' is empty");
}

Sequence task_of(const Sequence& clip, bool keep_shape) {
  Sequence s = clip;
  if (!keep_shape) s.hand_betas.resize(0);
  s.hand_orient.resize(0, 3);
  s.hand_pose.resize(0, 45);
  s.hand_transl.resize(0, 3);
  s.joints.resize(0, 63);
  s.joints_init.resize(0, 63);
  s.verts.resize(0, 0);
  return s;
}

bool is_mesh_unit(const std::string& unit) {
  return unit == "m" || unit == "cm" || unit == "mm";
}

namespace {

/// `from`'s rows after `to`'s; `to` takes them as they are when the sequence has no frames yet.
template <typename M>
void append_rows(M& to, const M& from, const char* key, bool first) {
  if (first) {
    to = from;
    return;
  }
  GEARS_CHECK((to.rows() == 0) == (from.rows() == 0), "append_frames: key '", key, "' has ",
              to.rows(), " frames in the sequence and ", from.rows(), " in what is appended");
  if (from.rows() == 0) return;
  GEARS_CHECK(to.cols() == from.cols(), "append_frames: key '", key, "' is ", to.cols(),
              " wide in the sequence and ", from.cols(), " in what is appended");
  const auto old = to.rows();
  to.conservativeResize(old + from.rows(), Eigen::NoChange);
  to.bottomRows(from.rows()) = from;
}

}  // namespace

void append_frames(Sequence& seq, const Sequence& more) {
  if (more.num_frames() == 0) return;
  const bool first = seq.num_frames() == 0;
  append_rows(seq.obj_transl, more.obj_transl, "obj_transl", first);
  append_rows(seq.obj_orient, more.obj_orient, "obj_orient", first);
  append_rows(seq.wrist_pos, more.wrist_pos, "wrist_pos", first);
  append_rows(seq.wrist_orient, more.wrist_orient, "wrist_orient", first);
  append_rows(seq.hand_orient, more.hand_orient, "hand_orient", first);
  append_rows(seq.hand_pose, more.hand_pose, "hand_pose", first);
  append_rows(seq.hand_transl, more.hand_transl, "hand_transl", first);
  append_rows(seq.joints, more.joints, "joints", first);
  append_rows(seq.joints_init, more.joints_init, "joints_init", first);
  append_rows(seq.verts, more.verts, "verts", first);
  if (seq.hand_betas.size() == 0) seq.hand_betas = more.hand_betas;
}

}  // namespace gears
