/// @brief Static grasp synthesis: the acceptance rule re-measured independently, diversity
/// and determinism.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <bitset>
#include <filesystem>
#include <set>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/grasp_synthesis.hpp"
#include "gears/data/object_mesh.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/geometry/voxelize.hpp"
#include "gears/hand/open_hand.hpp"

namespace gears {
namespace {

/// The shipped open hand, else the generator's (cached in the build tree: generating takes
/// seconds).
const HandModel& open_hand() {
  static const HandModel h = [] {
    const std::string p = std::string(GEARS_SOURCE_DIR) + "/assets/hands/open_right.npz";
    if (std::filesystem::exists(p)) return HandModel::load(p);
    const std::filesystem::path dir = std::filesystem::path(GEARS_BINARY_DIR) / "tmp_grasp_tests";
    const std::string cached = (dir / "open_right.npz").string();
    if (std::filesystem::exists(cached)) return HandModel::load(cached);
    std::filesystem::create_directories(dir);
    HandModel m = make_open_hand();
    m.save(cached);
    return m;
  }();
  return h;
}

GraspSynthesisOptions small_options(int count) {
  GraspSynthesisOptions o;
  o.count = count;
  o.batch_size = 32;
  o.max_batches = 1;
  return o;
}

struct Synthesised {
  ProceduralObject object;
  std::vector<StaticGrasp> grasps;
  GraspSynthesisStats stats;
};

const Synthesised& sphere_grasps() {
  static const Synthesised s = [] {
    torch::set_num_threads(2);
    Synthesised r;
    r.object = make_procedural_object(ObjectKind::kSphere, 0.08, 1, 64);
    GraspSynthesisOptions o = small_options(100);
    o.batch_size = 16;
    r.grasps = synthesize_grasps(open_hand(), r.object.mesh, r.object.name, o, 11, {}, &r.stats);
    return r;
  }();
  return s;
}

TEST(GraspSynthesis, AcceptedGraspsMeetTheRuleWhenReMeasured) {
  const Synthesised& s = sphere_grasps();
  ASSERT_GE(s.grasps.size(), 3u) << "tried " << s.stats.tried << ", accepted " << s.stats.accepted
                                 << ", too deep " << s.stats.rejected_penetration
                                 << ", too few contacts " << s.stats.rejected_contacts
                                 << ", volume " << s.stats.rejected_volume;
  const HandModel& hand = open_hand();
  const std::vector<int> fingers = vertex_fingers(hand);
  const MeshQuery object(s.object.mesh);
  // The procedural sphere: radius 4 cm resting on z = 0.
  const Vec3 centre(0, 0, 0.04f);
  const float radius = 0.04f;
  for (const StaticGrasp& g : s.grasps) {
    const PosedHand posed = pose_hand(hand, grasp_hand_pose(g));
    const TriangleMesh mesh(posed.verts, hand.faces);
    const float pd = penetration_depth(object, posed.verts);
    const double iv = intersection_volume(mesh, s.object.mesh, 0.005);
    const uint8_t touch = finger_contacts(object, posed.verts, fingers);
    EXPECT_LT(pd, 0.002f);
    EXPECT_LT(iv, 1e-6);
    EXPECT_TRUE(touch & kThumbBit);
    EXPECT_GE(std::bitset<8>(touch).count(), 3u);
    EXPECT_NEAR(pd, g.penetration_depth, 1e-6f);
    EXPECT_NEAR(iv, g.intersection_volume, 1e-9);
    EXPECT_EQ(touch, g.contact_fingers);
    // Independently of the mesh: the analytic sphere (the mesh is within a fraction of a
    // millimetre of it).
    float deepest = 0;
    std::array<float, kNumFingers> nearest;
    nearest.fill(1e9f);
    for (int v = 0; v < posed.verts.rows(); ++v) {
      const float d = (posed.verts.row(v).transpose() - centre).norm() - radius;
      deepest = std::max(deepest, -d);
      if (fingers[v] >= 0) nearest[fingers[v]] = std::min(nearest[fingers[v]], d);
    }
    EXPECT_LT(deepest, 0.0025f);
    int touching = 0;
    for (float d : nearest) touching += d < 0.0025f;
    EXPECT_LT(nearest[0], 0.0025f);
    EXPECT_GE(touching, 3);
    EXPECT_EQ(g.object, s.object.name);
    EXPECT_EQ(g.pose.size(), 45);
  }
}

TEST(GraspSynthesis, GraspsOfOneObjectDiffer) {
  const Synthesised& s = sphere_grasps();
  ASSERT_GE(s.grasps.size(), 3u);
  const HandModel& hand = open_hand();
  std::set<std::string> types;
  Vec3 mean_palm = Vec3::Zero();
  for (size_t i = 0; i < s.grasps.size(); ++i) {
    types.insert(s.grasps[i].type);
    for (size_t j = 0; j < i; ++j) EXPECT_GE(grasp_distance(hand, s.grasps[i], s.grasps[j]), 0.01f);
    // Palm normal (−y at rest) in the object frame.
    const Mat3 R = axis_angle_to_matrix(s.grasps[i].orient.cast<double>()).cast<float>();
    mean_palm += -R.col(1);
  }
  mean_palm /= static_cast<float>(s.grasps.size());
  EXPECT_LT(mean_palm.norm(), 0.8f) << "grasps all come from one side";
  EXPECT_EQ(types.size(), 2u) << "expected power and precision grasps";
}

TEST(GraspSynthesis, DeterministicForASeed) {
  torch::set_num_threads(2);
  const ProceduralObject box = make_procedural_object(ObjectKind::kBox, 0.07, 2, 48);
  GraspSynthesisOptions o = small_options(4);
  o.batch_size = 12;
  o.stage1_steps = 15;
  o.stage2_steps = 30;
  o.betas_std = 0.5f;
  GraspSynthesisStats s1, s2, s3;
  const auto a = synthesize_grasps(open_hand(), box.mesh, box.name, o, 5, {}, &s1);
  const auto b = synthesize_grasps(open_hand(), box.mesh, box.name, o, 5, {}, &s2);
  const auto c = synthesize_grasps(open_hand(), box.mesh, box.name, o, 6, {}, &s3);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(s1.accepted, s2.accepted);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pose, b[i].pose);
    EXPECT_EQ(a[i].orient, b[i].orient);
    EXPECT_EQ(a[i].transl, b[i].transl);
    EXPECT_EQ(a[i].betas, b[i].betas);
    EXPECT_EQ(a[i].penetration_depth, b[i].penetration_depth);
  }
  // Another seed starts elsewhere.
  if (!a.empty() && !c.empty()) {
    EXPECT_NE(a[0].transl, c[0].transl);
  }
  EXPECT_EQ(s1.tried, s2.tried);
  EXPECT_LE(s1.tried, 12);
}

// The object rests on its lowest point (sequence synthesis puts it on the table): no hand
// vertex below that plane, neither at the grasp nor at the reach's noise-free start, and so
// the sequences made from the grasps pass the table check.
TEST(GraspSynthesis, HandStaysAboveTheSupportPlane) {
  const Synthesised& s = sphere_grasps();
  ASSERT_GE(s.grasps.size(), 3u);
  const HandModel& hand = open_hand();
  const float plane = s.object.mesh.vertices.col(2).minCoeff();
  EXPECT_NEAR(plane, 0.0f, 1e-3f);  // the procedural sphere rests on z = 0
  EXPECT_EQ(support_plane_z(s.object.mesh), plane);
  const GraspSynthesisOptions o;
  for (const StaticGrasp& g : s.grasps) {
    const PosedHand posed = pose_hand(hand, grasp_hand_pose(g));
    EXPECT_GE(posed.verts.col(2).minCoeff(), plane + o.support_clearance);
    StaticGrasp start = g;
    start.pose = mean_hand_pose(hand);
    start.transl = g.transl - o.reach_distance * palm_normal(g.orient);
    EXPECT_GE(pose_hand(hand, grasp_hand_pose(start)).verts.col(2).minCoeff(), plane);
  }
  SequenceSynthesisOptions so;
  so.carry_frames = 10;
  const SequenceSynthesizer synth(hand, s.object.mesh, so);
  for (size_t i = 0; i < 3; ++i) {
    const SynthesizedSequence r = synth.synthesize(s.grasps[i], "sphere.obj", 40 + i);
    EXPECT_NE(r.reject, SequenceReject::kBelowTable) << "grasp " << i << ": " << r.min_hand_z;
  }
}

// The plane is the object's own lowest point, wherever the template puts it: a box lifted by
// 10 cm is grasped from above z = 0.1, and with the plane off the same seed goes below it.
TEST(GraspSynthesis, SupportPlaneFollowsTheObject) {
  torch::set_num_threads(2);
  ProceduralObject box = make_procedural_object(ObjectKind::kBox, 0.06, 3, 32);
  box.mesh.vertices.col(2).array() += 0.1f;
  GraspSynthesisOptions o = small_options(100);
  o.batch_size = 12;
  o.stage2_steps = 80;
  GraspSynthesisStats st;
  const auto grasps = synthesize_grasps(open_hand(), box.mesh, box.name, o, 3, {}, &st);
  ASSERT_GE(grasps.size(), 2u) << "tried " << st.tried << ", too deep " << st.rejected_penetration
                               << ", contacts " << st.rejected_contacts << ", support "
                               << st.rejected_support;
  for (const StaticGrasp& g : grasps)
    EXPECT_GE(pose_hand(open_hand(), grasp_hand_pose(g)).verts.col(2).minCoeff(), 0.1f);
  EXPECT_EQ(st.tried, st.accepted + st.rejected_penetration + st.rejected_contacts +
                          st.rejected_volume + st.rejected_support);
  o.support_plane = false;
  o.min_approach_z = -1.0f;
  float lowest = 1.0f;
  for (const StaticGrasp& g : synthesize_grasps(open_hand(), box.mesh, box.name, o, 3))
    lowest = std::min(lowest, pose_hand(open_hand(), grasp_hand_pose(g)).verts.col(2).minCoeff());
  EXPECT_LT(lowest, 0.1f);
}

TEST(GraspSynthesis, RejectsBadInput) {
  EXPECT_THROW(synthesize_grasps(open_hand(), TriangleMesh(), "empty", small_options(1), 0), Error);
  const ProceduralObject ball = make_procedural_object(ObjectKind::kSphere, 0.05, 1, 32);
  EXPECT_THROW(synthesize_grasps(open_hand().mirrored(), ball.mesh, "ball", small_options(1), 0),
               Error);
  EXPECT_TRUE(synthesize_grasps(open_hand(), ball.mesh, "ball", small_options(0), 0).empty());
}

}  // namespace
}  // namespace gears
