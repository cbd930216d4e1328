/// @file
/// @brief Mirroring (DESIGN §3): twice is the identity, and the mirrored parameters posed with
/// the left model give the mirrored joints and vertices.
#include "gears/data/mirror.hpp"

#include <gtest/gtest.h>

#include "data/sequence_test_util.hpp"
#include "gears/core/joints.hpp"
#include "gears/data/sequence_synthesis.hpp"

using namespace gears;
using gears::test::closed_right_hand;
using gears::test::pose_params;

namespace {

/// A synthesised right-hand sequence of a box, with vertices and joints_init filled.
Sequence right_sequence(const HandModel& model) {
  const TriangleMesh object = test::resting_box(Vec3(0.07f, 0.05f, 0.04f));
  SequenceSynthesisOptions opt;
  opt.approach_frames = 6;
  opt.carry_frames = 4;
  const SequenceSynthesizer synth(model, object, opt);
  StaticGrasp g = test::grasp_from_above(model, object, 0.003f);
  g.betas = Eigen::VectorXf::LinSpaced(model.num_betas(), -0.8f, 0.6f);
  Sequence s = synth.synthesize(g, "box.ply", 9).sequence;
  s.joints_init = s.joints * 1.01f;
  s.verts.resize(s.num_frames(), 3 * model.num_verts());
  for (int t = 0; t < s.num_frames(); ++t) {
    const Points v = pose_params(model, s.hand_betas, s.hand_orient.row(t).transpose(),
                                 s.hand_pose.row(t).transpose(), s.hand_transl.row(t).transpose())
                         .verts;
    s.verts.row(t) = Eigen::Map<const Eigen::RowVectorXf>(v.data(), v.size());
  }
  s.obj_verts = object.vertices;
  s.obj_faces = object.faces;
  return s;
}

void check_posing_matches(const HandModel& left, const Sequence& m) {
  ASSERT_EQ(m.side, "left");
  for (int t = 0; t < m.num_frames(); ++t) {
    const PosedHand h =
        pose_params(left, m.hand_betas, m.hand_orient.row(t).transpose(),
                    m.hand_pose.row(t).transpose(), m.hand_transl.row(t).transpose());
    EXPECT_LT((h.joints - m.joints_at(t)).cwiseAbs().maxCoeff(), 3e-5) << "frame " << t;
    const Eigen::Map<const Points> mv(m.verts.row(t).data(), left.num_verts(), 3);
    EXPECT_LT((h.verts - mv).cwiseAbs().maxCoeff(), 3e-5) << "frame " << t;
    EXPECT_LT((m.wrist_pos.row(t) - h.joints.row(0)).norm(), 3e-5);
  }
}

}  // namespace

TEST(Mirror, AxisAngleMirrorIsMRM) {
  const Vec3 aa(0.3f, -1.1f, 0.6f);
  const Mat3d M = Vec3d(-1, 1, 1).asDiagonal();
  const Mat3d R = axis_angle_to_matrix(aa.cast<double>());
  EXPECT_TRUE(axis_angle_to_matrix(mirror_axis_angle(aa).cast<double>()).isApprox(M * R * M, 1e-6));
}

TEST(Mirror, MeshIsReflectedAndStaysOutward) {
  TriangleMesh m = test::resting_box(Vec3(0.1f, 0.05f, 0.02f));
  m.vertices.col(0).array() += 0.3f;
  const TriangleMesh r = mirror_mesh(m);
  EXPECT_NEAR(r.volume(), m.volume(), 1e-9);  // positive: faces reversed
  EXPECT_NEAR(r.bounding_box().center().x(), -m.bounding_box().center().x(), 1e-6);
  EXPECT_TRUE(mirror_mesh(r).vertices == m.vertices && mirror_mesh(r).faces == m.faces);
}

TEST(Mirror, TwiceIsTheIdentity) {
  const HandModel& right = closed_right_hand();
  const HandModel left = right.mirrored();
  const Sequence s = right_sequence(right);
  const Sequence m = mirror_sequence(s, right, left, "box.mirror.ply");
  EXPECT_EQ(m.obj_mesh, "box.mirror.ply");
  const Sequence back = mirror_sequence(m, left, right, "box.ply");
  EXPECT_EQ(back.side, "right");
  EXPECT_EQ(back.obj_mesh, "box.ply");
  EXPECT_TRUE(back.obj_verts == s.obj_verts && back.obj_faces == s.obj_faces);
  EXPECT_TRUE(back.joints == s.joints && back.verts == s.verts &&
              back.joints_init == s.joints_init);
  EXPECT_TRUE(back.hand_pose == s.hand_pose && back.hand_orient == s.hand_orient);
  EXPECT_TRUE(back.wrist_pos == s.wrist_pos && back.wrist_orient == s.wrist_orient);
  EXPECT_TRUE(back.obj_transl == s.obj_transl && back.obj_orient == s.obj_orient);
  EXPECT_LT((back.hand_transl - s.hand_transl).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Mirror, MirroredParamsPosedWithTheLeftModelGiveTheMirroredHand) {
  const HandModel& right = closed_right_hand();
  const HandModel left = right.mirrored();
  const Sequence m = mirror_sequence(right_sequence(right), right, left, "box.mirror.ply");
  check_posing_matches(left, m);
  // The object's mirrored template under the mirrored pose is the mirrored posed object.
  const Sequence s = right_sequence(right);
  const RigidTransform o =
      RigidTransform::from_axis_angle(s.obj_orient.row(3).transpose().cast<double>(),
                                      s.obj_transl.row(3).transpose().cast<double>());
  const RigidTransform om =
      RigidTransform::from_axis_angle(m.obj_orient.row(3).transpose().cast<double>(),
                                      m.obj_transl.row(3).transpose().cast<double>());
  EXPECT_LT((om.apply(m.obj_verts) - mirror_points(o.apply(s.obj_verts))).cwiseAbs().maxCoeff(),
            1e-5);
}

TEST(Mirror, TranslationAccountsForALeftModelWithItsOwnWrist) {
  // A left model that is not the exact mirror: its template is shifted, so its rest wrist is
  // not M·J0 of the right hand. The mirrored hand must still land on the mirrored joints.
  const HandModel& right = closed_right_hand();
  HandModel left = right.mirrored();
  left.v_template.rowwise() += Eigen::RowVector3f(0.01f, -0.02f, 0.005f);
  Sequence s = right_sequence(right);
  Sequence m = mirror_sequence(s, right, left, "box.mirror.ply");
  for (int t = 0; t < m.num_frames(); ++t) {
    const PosedHand h =
        pose_params(left, m.hand_betas, m.hand_orient.row(t).transpose(),
                    m.hand_pose.row(t).transpose(), m.hand_transl.row(t).transpose());
    // The shift moves every vertex rigidly, so the joints match exactly.
    EXPECT_LT((h.joints - m.joints_at(t)).cwiseAbs().maxCoeff(), 3e-5) << "frame " << t;
  }
  EXPECT_THROW(mirror_sequence(s, left, right, ""), Error);  // side mismatch
}

TEST(Mirror, GraspMirrorMatchesPosing) {
  const HandModel& right = closed_right_hand();
  const HandModel left = right.mirrored();
  StaticGrasp g = test::grasp_from_above(right, test::resting_box(Vec3(0.05f, 0.05f, 0.05f)), 0.0f);
  const StaticGrasp m = mirror_grasp(g, right, left);
  const PosedHand a = pose_params(right, g.betas, g.orient, g.pose, g.transl);
  const PosedHand b = pose_params(left, m.betas, m.orient, m.pose, m.transl);
  EXPECT_LT((b.verts - mirror_points(a.verts)).cwiseAbs().maxCoeff(), 3e-5);
}
