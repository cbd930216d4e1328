/// @brief Grasp quality functions on cases with known answers.
#include <gtest/gtest.h>

#include "../hand/test_hand.hpp"
#include "gears/core/error.hpp"
#include "gears/data/grasp_quality.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/geometry/voxelize.hpp"

namespace gears {
namespace {

TriangleMesh moved(TriangleMesh m, const Vec3& t) {
  m.vertices.rowwise() += t.transpose();
  return m;
}

TEST(GraspQuality, PenetrationDepthOfVerticesAtKnownDepth) {
  const MeshQuery cube(box(Vec3(0.1f, 0.1f, 0.1f)));
  Points p(4, 3);
  p << 0.2f, 0, 0,   // outside
      0.045f, 0, 0,  // 5 mm deep
      0, 0, 0.03f,   // 20 mm deep (nearest face z = 0.05)
      0, 0.049f, 0;  // 1 mm deep
  EXPECT_NEAR(penetration_depth(cube, p), 0.02f, 1e-5f);
  EXPECT_NEAR(penetration_depth(cube, p.topRows(2)), 0.005f, 1e-5f);
  EXPECT_EQ(penetration_depth(cube, p.topRows(1)), 0.0f);
  EXPECT_EQ(penetration_depth(cube, Points(0, 3)), 0.0f);
  const Eigen::VectorXf d = hand_signed_distances(cube, p);
  EXPECT_NEAR(d[0], 0.01f, 1e-6f);  // beyond the box + cutoff: reported as the cutoff
  EXPECT_NEAR(d[1], -0.005f, 1e-5f);
}

TEST(GraspQuality, IntersectionVolumeOfOverlappingBoxes) {
  // A hand-sized slab (8 × 2 × 10 cm) overlapping a 6 cm cube by 6 × 2 × 6 cm = 72 cm³.
  const TriangleMesh hand = box(Vec3(0.08f, 0.02f, 0.10f));
  const TriangleMesh object = moved(box(Vec3(0.06f, 0.06f, 0.06f)), Vec3(0, 0.02f, 0));
  const MeshQuery oq(object);
  const std::vector<int> fingers(hand.num_vertices(), -1);
  const GraspQuality q = measure_grasp(oq, hand, fingers);
  EXPECT_NEAR(q.intersection_volume, 72e-6f, 72e-6f * 0.05f);
  // A finer pitch agrees; disjoint boxes give zero.
  GraspQualityOptions fine;
  fine.voxel_pitch = 0.0025;
  EXPECT_NEAR(measure_grasp(oq, hand, fingers, fine).intersection_volume, 72e-6f, 72e-6f * 0.05f);
  const TriangleMesh far = moved(hand, Vec3(0, 0.2f, 0));
  EXPECT_EQ(measure_grasp(oq, far, fingers).intersection_volume, 0.0f);
  // stop_early skips the volume of a hand with no finger contact.
  const GraspAcceptance rule;
  EXPECT_EQ(measure_grasp(oq, hand, fingers, {}, &rule).intersection_volume, -1.0f);
}

TEST(GraspQuality, FingerContactsWithinTwoMillimetresOrInside) {
  const MeshQuery cube(box(Vec3(0.1f, 0.1f, 0.1f)));
  Points p(5, 3);
  p << 0.051f, 0, 0,  // thumb, 1 mm outside: touches
      0.053f, 0, 0,   // index, 3 mm outside: does not
      0, 0, 0.02f,    // middle, deep inside: touches
      0, 0.0505f, 0,  // palm at the surface: not a finger
      0, 0, 0.0535f;  // pinky, 3.5 mm outside: does not
  const std::vector<int> finger = {0, 1, 2, -1, 4};
  EXPECT_EQ(finger_contacts(cube, p, finger), kThumbBit | kMiddleBit);
  EXPECT_EQ(finger_contacts(cube, p, finger, 0.004f),
            kThumbBit | kIndexBit | kMiddleBit | kPinkyBit);
  EXPECT_THROW(finger_contacts(cube, p, {0, 1}), Error);
}

TEST(GraspQuality, ContactNormalResidualOfOpposingAndParallelContacts) {
  const MeshQuery cube(box(Vec3(0.1f, 0.1f, 0.1f)));
  Points opposing(2, 3);
  opposing << 0.051f, 0, 0, -0.051f, 0.01f, 0;
  EXPECT_NEAR(contact_normal_residual(cube, opposing, {0, 1}), 0.0f, 1e-5f);
  Points same(2, 3);
  same << 0.051f, 0.01f, 0, 0.051f, -0.01f, 0;
  EXPECT_NEAR(contact_normal_residual(cube, same, {0, 1}), 1.0f, 1e-5f);
  // Three contacts on three mutually orthogonal faces: |(1,1,1)| / 3.
  Points corner(3, 3);
  corner << 0.051f, 0, 0, 0, 0.051f, 0, 0, 0, 0.051f;
  EXPECT_NEAR(contact_normal_residual(cube, corner, {0, 1, -1}), std::sqrt(3.0f) / 3.0f, 1e-5f);
}

TEST(GraspQuality, VertexFingersFollowDominantSkinningJoint) {
  const HandModel hand = test::make_test_hand();
  const std::vector<int> f = vertex_fingers(hand);
  ASSERT_EQ(static_cast<int>(f.size()), hand.num_verts());
  for (int v = 0; v < hand.num_verts(); ++v) {
    int k = 0;
    hand.weights.row(v).maxCoeff(&k);
    EXPECT_EQ(f[v], joint_finger(k));
  }
  // The tip vertices belong to their own fingers (thumb, index, middle, ring, pinky).
  for (int i = 0; i < kNumFingers; ++i) EXPECT_EQ(f[hand.tip_vertex_ids[i]], i);
  EXPECT_EQ(joint_finger(0), -1);
  EXPECT_EQ(joint_finger(7), 4);   // MANO's third finger is the pinky
  EXPECT_EQ(joint_finger(10), 3);  // and the fourth the ring finger
}

TEST(GraspQuality, AcceptanceRule) {
  const GraspAcceptance rule;
  GraspQuality q;
  q.penetration_depth = 0.0015f;
  q.intersection_volume = 0.5e-6f;
  q.contact_fingers = kThumbBit | kIndexBit | kMiddleBit;
  EXPECT_TRUE(rule.accepts(q));
  EXPECT_EQ(q.num_contact_fingers(), 3);
  GraspQuality deep = q;
  deep.penetration_depth = 0.0021f;
  EXPECT_FALSE(rule.accepts(deep));
  GraspQuality big = q;
  big.intersection_volume = 1.1e-6f;
  EXPECT_FALSE(rule.accepts(big));
  GraspQuality unmeasured = q;
  unmeasured.intersection_volume = -1;
  EXPECT_FALSE(rule.accepts(unmeasured));
  GraspQuality no_thumb = q;
  no_thumb.contact_fingers = kIndexBit | kMiddleBit | kRingBit | kPinkyBit;
  EXPECT_FALSE(rule.accepts(no_thumb));
  GraspQuality two = q;
  two.contact_fingers = kThumbBit | kIndexBit;
  EXPECT_FALSE(rule.accepts(two));
  StaticGrasp g;
  g.contact_fingers = kThumbBit | kRingBit | kPinkyBit;
  EXPECT_EQ(g.num_contact_fingers(), 3);
  EXPECT_TRUE(g.thumb_in_contact());
}

}  // namespace
}  // namespace gears
