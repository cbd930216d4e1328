/// @file
/// @brief Sequence synthesis (paper §3.5): ends at the grasp, starts out of contact, follows
/// Eq. 15–17, carries the object rigidly, rejects intersecting reaches, is deterministic.
#include "gears/data/sequence_synthesis.hpp"

#include <gtest/gtest.h>

#include "data/sequence_test_util.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/rotation.hpp"
#include "gears/geometry/mesh_query.hpp"

using namespace gears;
using gears::test::closed_right_hand;
using gears::test::grasp_from_above;
using gears::test::pose_params;
using gears::test::resting_box;

namespace {

RigidTransform object_pose(const Sequence& s, int t) {
  return RigidTransform::from_axis_angle(s.obj_orient.row(t).transpose().cast<double>(),
                                         s.obj_transl.row(t).transpose().cast<double>());
}

PosedHand pose_frame(const HandModel& m, const Sequence& s, int t) {
  return pose_params(m, s.hand_betas, s.hand_orient.row(t).transpose(),
                     s.hand_pose.row(t).transpose(), s.hand_transl.row(t).transpose());
}

double max_abs_diff(const Points& a, const Points& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace

TEST(SequenceSynthesis, MovingParamsRigidlyEqualsMovingThePosedHand) {
  const HandModel& model = closed_right_hand();
  Eigen::VectorXf betas = Eigen::VectorXf::LinSpaced(model.num_betas(), -1.0f, 1.0f);
  Eigen::VectorXf pose = Eigen::VectorXf::LinSpaced(45, -0.3f, 0.4f);
  Vec3 orient(0.3f, -1.2f, 0.7f), transl(0.1f, -0.2f, 0.05f);
  const PosedHand before = pose_params(model, betas, orient, pose, transl);
  const RigidTransform move =
      RigidTransform::from_axis_angle(Vec3d(-0.4, 0.9, 2.0), Vec3d(0.3, 0.1, -0.2));
  const Vec3 J0 = (model.J_regressor.row(0) * shaped_vertices(model, betas)).transpose();
  move_hand_rigidly(move, J0, orient, transl);
  const PosedHand after = pose_params(model, betas, orient, pose, transl);
  EXPECT_LT(max_abs_diff(after.verts, move.apply(before.verts)), 1e-5);
  EXPECT_LT(max_abs_diff(after.joints, move.apply(before.joints)), 1e-5);
}

TEST(SequenceSynthesis, PalmNormalOfTheRestHandIsMinusY) {
  EXPECT_TRUE(palm_normal(Vec3::Zero()).isApprox(Vec3(0, -1, 0)));
  EXPECT_TRUE(palm_normal(Vec3(M_PI / 2, 0, 0)).isApprox(Vec3(0, 0, -1), 1e-6f));
}

TEST(SequenceSynthesis, EndsAtTheGraspStartsOutOfContactAndCarriesRigidly) {
  const HandModel& model = closed_right_hand();
  const TriangleMesh object = resting_box(Vec3(0.08f, 0.06f, 0.05f));
  const StaticGrasp grasp = grasp_from_above(model, object, 0.002f);
  SequenceSynthesisOptions opt;
  const SequenceSynthesizer synth(model, object, opt);
  const SynthesizedSequence r = synth.synthesize(grasp, "box.ply", 42);
  ASSERT_TRUE(r.accepted()) << sequence_reject_name(r.reject);
  const Sequence& s = r.sequence;
  s.validate("synthesised");
  const int Ta = opt.approach_frames, G = r.grasp_frame;
  ASSERT_EQ(s.num_frames(), Ta + opt.carry_frames);
  ASSERT_EQ(G, Ta - 1);
  EXPECT_EQ(s.obj_mesh, "box.ply");

  // The grasp frame is the grasp: same pose, and the hand in the object's frame is the grasp.
  EXPECT_TRUE(Eigen::VectorXf(s.hand_pose.row(G).transpose()) == grasp.pose);
  const PosedHand g = pose_params(model, grasp.betas, grasp.orient, grasp.pose, grasp.transl);
  const RigidTransform og = object_pose(s, G);
  EXPECT_LT(max_abs_diff(og.inverse().apply(s.joints_at(G)), g.joints), 2e-5);

  // The object rests on the table at the start.
  const Points obj0 = object_pose(s, 0).apply(object.vertices);
  EXPECT_NEAR(obj0.col(2).minCoeff(), 0.0, 1e-5);

  // Frame 0 is out of contact: every hand vertex more than 1 cm from the object.
  const MeshQuery q(object);
  const PosedHand h0 = pose_frame(model, s, 0);
  const Points v0 = object_pose(s, 0).inverse().apply(h0.verts);
  EXPECT_GT(q.unsigned_distance_batch(v0).minCoeff(), 0.01f);
  EXPECT_FALSE(q.is_inside_batch(v0).any());
  EXPECT_GT(r.start_distance, 0.01);

  // Every stored frame is consistent: posing the stored parameters gives the stored joints, and
  // the wrist inputs are the posed wrist joint and the global orientation.
  for (int t = 0; t < s.num_frames(); ++t) {
    const PosedHand h = pose_frame(model, s, t);
    EXPECT_LT(max_abs_diff(h.joints, s.joints_at(t)), 2e-5) << "frame " << t;
    EXPECT_LT((s.wrist_pos.row(t) - h.joints.row(0)).norm(), 1e-5);
    EXPECT_TRUE(s.wrist_orient.row(t) == s.hand_orient.row(t));
  }

  // Eq. 15 with the minimum-jerk warp: the wrist moves along the negative palm normal by
  // (Ta − 1)·speed/fps, on a straight line, at the warped fraction of the way.
  const Vec3 w0 = s.wrist_pos.row(0).transpose(), wg = s.wrist_pos.row(G).transpose();
  const double reach = (Ta - 1) * opt.reach_speed / opt.fps;
  EXPECT_NEAR((wg - w0).norm(), reach, 1e-5);
  const Vec3 n = og.R.cast<float>() * palm_normal(grasp.orient);
  EXPECT_GT((wg - w0).normalized().dot(n), 0.9999f);
  for (int t : {3, 10, 15, 22}) {
    const double u = static_cast<double>(t) / (Ta - 1);
    const double w = u * u * u * (10 - 15 * u + 6 * u * u);
    const Vec3 expect = ((1 - w) * w0.cast<double>() + w * wg.cast<double>()).cast<float>();
    EXPECT_LT((s.wrist_pos.row(t).transpose() - expect).norm(), 1e-5) << t;
    // Eq. 16: each joint rotation lies on the slerp between the start and the grasp.
    for (int k : {0, 7, 14}) {
      const Vec3d a = s.hand_pose.block<1, 3>(0, 3 * k).transpose().cast<double>();
      const Vec3d b = s.hand_pose.block<1, 3>(G, 3 * k).transpose().cast<double>();
      const Vec3d got = s.hand_pose.block<1, 3>(t, 3 * k).transpose().cast<double>();
      EXPECT_LT(geodesic_distance(axis_angle_to_matrix(got),
                                  axis_angle_to_matrix(slerp_axis_angle(a, b, w))),
                1e-5);
    }
  }

  // Carry: the hand is fixed in the object's frame while the object moves (lifted and back).
  const Vec3d centre = object.bounding_box().center().cast<double>();
  const double z0 = object_pose(s, 0).apply(centre).z();
  double lift = 0;
  for (int t = G; t < s.num_frames(); ++t) {
    const RigidTransform o = object_pose(s, t);
    EXPECT_LT(max_abs_diff(o.inverse().apply(s.joints_at(t)), g.joints), 3e-5) << t;
    lift = std::max(lift, o.apply(centre).z() - z0);
  }
  EXPECT_GE(lift, opt.lift_min - 1e-4);
  EXPECT_LE(lift, opt.lift_max + 1e-4);
  const Points objT = object_pose(s, s.num_frames() - 1).apply(object.vertices);
  EXPECT_NEAR(objT.col(2).minCoeff(), 0.0, 1e-4);  // put down again
}

TEST(SequenceSynthesis, SameSeedSameSequenceOtherSeedOther) {
  const HandModel& model = closed_right_hand();
  const TriangleMesh object = resting_box(Vec3(0.08f, 0.06f, 0.05f));
  const StaticGrasp grasp = grasp_from_above(model, object, 0.002f);
  SequenceSynthesisOptions opt;
  opt.approach_frames = 12;
  opt.carry_frames = 6;
  const SequenceSynthesizer synth(model, object, opt);
  const Sequence a = synth.synthesize(grasp, "m", 5).sequence;
  const Sequence b = synth.synthesize(grasp, "m", 5).sequence;
  const Sequence c = synth.synthesize(grasp, "m", 6).sequence;
  EXPECT_TRUE(a.joints == b.joints && a.hand_pose == b.hand_pose && a.obj_transl == b.obj_transl);
  EXPECT_FALSE(a.joints == c.joints);
}

TEST(SequenceSynthesis, DropsReachesThatCutThroughTheObject) {
  const HandModel& model = closed_right_hand();
  const TriangleMesh object = resting_box(Vec3(0.08f, 0.06f, 0.05f));
  // The "grasp" sinks 4 cm into the box: the last frames intersect.
  const StaticGrasp deep = grasp_from_above(model, object, -0.04f);
  SequenceSynthesisOptions opt;
  opt.approach_frames = 10;
  opt.carry_frames = 0;
  const SequenceSynthesizer strict(model, object, opt);
  const SynthesizedSequence r = strict.synthesize(deep, "m", 1);
  EXPECT_EQ(r.reject, SequenceReject::kIntersection);
  EXPECT_GT(r.max_intersection_volume, opt.max_intersection_volume);
  // The volume is bounded by the hand's own volume and grows with depth.
  const PosedHand h = pose_params(model, deep.betas, deep.orient, deep.pose, deep.transl);
  const double hand_volume = TriangleMesh(h.verts, model.faces).volume();
  EXPECT_LT(r.max_intersection_volume, 1.2 * hand_volume);
  const StaticGrasp shallow = grasp_from_above(model, object, -0.005f);
  const PosedHand hs =
      pose_params(model, shallow.betas, shallow.orient, shallow.pose, shallow.transl);
  EXPECT_LT(strict.intersection_volume(hs.verts), strict.intersection_volume(h.verts));
  const PosedHand far =
      pose_params(model, deep.betas, deep.orient, deep.pose, deep.transl + Vec3(0, 0, 0.3f));
  EXPECT_EQ(strict.intersection_volume(far.verts), 0.0);
  EXPECT_GT(strict.min_distance(far.verts), 0.2);
  EXPECT_LT(strict.min_distance(h.verts), 0.0);

  opt.max_intersection_volume = 1.0;  // m³: nothing is too much
  const SequenceSynthesizer lax(model, object, opt);
  EXPECT_TRUE(lax.synthesize(deep, "m", 1).accepted());
}

TEST(SequenceSynthesis, DropsGraspsFromBelowTheTable) {
  const HandModel& model = closed_right_hand();
  const TriangleMesh object = resting_box(Vec3(0.08f, 0.06f, 0.05f));
  // Palm up under the box: the hand is below z = 0.
  StaticGrasp below = grasp_from_above(model, object, 0.002f, Vec3(-M_PI / 2, 0, 0));
  below.transl.z() -= 0.3f;
  SequenceSynthesisOptions opt;
  opt.approach_frames = 8;
  opt.carry_frames = 4;
  EXPECT_EQ(SequenceSynthesizer(model, object, opt).synthesize(below, "m", 2).reject,
            SequenceReject::kBelowTable);
  opt.table_check = false;
  EXPECT_TRUE(SequenceSynthesizer(model, object, opt).synthesize(below, "m", 2).accepted());
}

TEST(SequenceSynthesis, BadOptionsThrow) {
  SequenceSynthesisOptions opt;
  opt.approach_frames = 1;
  EXPECT_THROW(opt.validate(), Error);
  opt = {};
  opt.voxel_pitch = 0;
  EXPECT_THROW(opt.validate(), Error);
}
