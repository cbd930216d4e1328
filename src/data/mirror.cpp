/// @file
/// @brief Mirroring in x (DESIGN §3) of points, rotations, meshes, hand parameters, sequences.
#include "gears/data/mirror.hpp"

#include "gears/core/error.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

namespace {

Vec3 rest_wrist(const HandModel& model, const Eigen::VectorXf& betas) {
  return (model.J_regressor.row(0) * shaped_vertices(model, betas)).transpose();
}

std::string other_side(const std::string& side) {
  return side == "right" ? "left" : "right";
}

// Mirrors every 3-column block of a #T by 3K matrix of points.
MatrixXfR mirror_point_blocks(const MatrixXfR& m) {
  MatrixXfR out = m;
  for (Eigen::Index c = 0; c < out.cols(); c += 3) out.col(c) *= -1.0f;
  return out;
}

}  // namespace

Points mirror_points(const Points& p) {
  Points out = p;
  out.col(0) *= -1.0f;
  return out;
}

Vec3 mirror_axis_angle(const Vec3& aa) {
  return Vec3(aa[0], -aa[1], -aa[2]);
}

Points mirror_axis_angles(const Points& aa) {
  Points out = aa;
  out.col(1) *= -1.0f;
  out.col(2) *= -1.0f;
  return out;
}

Eigen::VectorXf mirror_pose(const Eigen::VectorXf& pose) {
  GEARS_CHECK(pose.size() % 3 == 0, "mirror_pose: ", pose.size(),
              " values are not axis-angle triples");
  Eigen::VectorXf out = pose;
  for (Eigen::Index i = 0; i < out.size(); i += 3) {
    out[i + 1] = -out[i + 1];
    out[i + 2] = -out[i + 2];
  }
  return out;
}

TriangleMesh mirror_mesh(const TriangleMesh& mesh) {
  TriangleMesh out(mirror_points(mesh.vertices), mesh.faces);
  out.faces.col(1).swap(out.faces.col(2));  // a reflection flips orientation
  return out;
}

Vec3 mirror_transl(const Vec3& transl, const Eigen::VectorXf& betas, const HandModel& source,
                   const HandModel& target) {
  const Vec3 w = rest_wrist(source, betas) + transl;
  return Vec3(-w[0], w[1], w[2]) - rest_wrist(target, betas);
}

Sequence mirror_sequence(const Sequence& seq, const HandModel& source, const HandModel& target,
                         const std::string& mirrored_obj_mesh) {
  GEARS_CHECK(seq.side == source.side, "mirror_sequence: the sequence is a ", seq.side,
              " hand but the source model is ", source.side);
  GEARS_CHECK(target.side == other_side(source.side), "mirror_sequence: the target model is ",
              target.side, ", expected ", other_side(source.side));
  Sequence m = seq;
  m.side = target.side;
  if (!mirrored_obj_mesh.empty() || !seq.has_embedded_mesh()) m.obj_mesh = mirrored_obj_mesh;
  if (seq.has_embedded_mesh()) {
    const TriangleMesh mm = mirror_mesh(TriangleMesh(seq.obj_verts, seq.obj_faces));
    m.obj_verts = mm.vertices;
    m.obj_faces = mm.faces;
  }
  m.obj_transl = mirror_points(seq.obj_transl);
  m.obj_orient = mirror_axis_angles(seq.obj_orient);
  m.wrist_pos = mirror_points(seq.wrist_pos);
  m.wrist_orient = mirror_axis_angles(seq.wrist_orient);
  if (seq.hand_orient.rows() > 0) m.hand_orient = mirror_axis_angles(seq.hand_orient);
  if (seq.hand_pose.rows() > 0) {
    for (Eigen::Index c = 0; c < m.hand_pose.cols(); c += 3) {
      m.hand_pose.col(c + 1) *= -1.0f;
      m.hand_pose.col(c + 2) *= -1.0f;
    }
  }
  if (seq.hand_transl.rows() > 0) {
    // transl' = M transl + (M J0_src − J0_tgt); J0 depends on β only, so the offset between the two
    // pivots is one vector for all frames.
    const Vec3 off = mirror_transl(Vec3::Zero(), seq.hand_betas, source, target);
    m.hand_transl = mirror_points(seq.hand_transl);
    m.hand_transl.rowwise() += off.transpose();
  }
  if (seq.joints.rows() > 0) m.joints = mirror_point_blocks(seq.joints);
  if (seq.joints_init.rows() > 0) m.joints_init = mirror_point_blocks(seq.joints_init);
  if (seq.verts.rows() > 0) m.verts = mirror_point_blocks(seq.verts);
  return m;
}

StaticGrasp mirror_grasp(const StaticGrasp& grasp, const HandModel& source,
                         const HandModel& target) {
  GEARS_CHECK(grasp.side == source.side, "mirror_grasp: the grasp is a ", grasp.side,
              " hand but the source model is ", source.side);
  StaticGrasp m = grasp;
  m.side = target.side;
  m.orient = mirror_axis_angle(grasp.orient);
  m.pose = mirror_pose(grasp.pose);
  m.transl = mirror_transl(grasp.transl, grasp.betas, source, target);
  return m;
}

}  // namespace gears
