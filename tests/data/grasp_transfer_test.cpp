/// @brief Grasp transfer to resized objects (paper §4.1): the scaling's fixed point, and
/// transferred grasps that touch the new surface, pass the acceptance rule re-measured, and
/// stay the grasp they came from.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "gears/core/error.hpp"
#include "gears/data/grasp_quality.hpp"
#include "gears/data/grasp_transfer.hpp"
#include "gears/data/object_mesh.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "sequence_test_util.hpp"

namespace gears {
namespace {

GraspSynthesisOptions transfer_options() {
  GraspSynthesisOptions o;
  o.count = 6;
  o.batch_size = 16;
  o.max_batches = 1;
  return o;
}

/// Grasps of a sphere of radius 4 cm resting on z = 0 (made once: synthesis takes seconds).
const std::vector<StaticGrasp>& sphere_grasps() {
  static const std::vector<StaticGrasp> g = [] {
    torch::set_num_threads(2);
    const TriangleMesh sphere = make_procedural_object(ObjectKind::kSphere, 0.08, 1, 64).mesh;
    return synthesize_grasps(test::closed_right_hand(), sphere, "sphere", transfer_options(), 5);
  }();
  return g;
}

const TriangleMesh& sphere() {
  static const TriangleMesh m = make_procedural_object(ObjectKind::kSphere, 0.08, 1, 64).mesh;
  return m;
}

TEST(GraspTransfer, ScalingKeepsTheRestingPointAndScalesTheExtent) {
  const TriangleMesh box = test::resting_box(Vec3(0.1f, 0.04f, 0.06f));
  const TriangleMesh big = scale_object(box, 1.5f);
  EXPECT_NEAR(big.vertices.col(2).minCoeff(), 0.0f, 1e-6f);
  EXPECT_TRUE(big.extent().isApprox(1.5f * box.extent(), 1e-5f));
  const Vec3 mid =
      0.5f * (big.vertices.colwise().minCoeff() + big.vertices.colwise().maxCoeff()).transpose();
  EXPECT_NEAR(mid.x(), 0.0f, 1e-6f);
  EXPECT_NEAR(mid.y(), 0.0f, 1e-6f);
  EXPECT_EQ(big.faces, box.faces);
  EXPECT_THROW(scale_object(box, 0.0f), Error);
}

TEST(GraspTransfer, TransferredGraspsTouchTheResizedSphereAndPassTheRule) {
  const std::vector<StaticGrasp>& grasps = sphere_grasps();
  ASSERT_GE(grasps.size(), 3u);
  const HandModel& hand = test::closed_right_hand();
  const std::vector<int> fingers = vertex_fingers(hand);
  for (float scale : {0.85f, 1.2f}) {
    GraspSynthesisStats st;
    const GraspTransfer t =
        transfer_grasps(hand, grasps, sphere(), scale, "sphere-t", transfer_options(), 9, &st);
    EXPECT_EQ(st.tried, static_cast<int>(grasps.size()));
    ASSERT_GE(t.grasps.size(), grasps.size() / 2) << "scale " << scale;
    const MeshQuery q(t.object);
    const Vec3 centre(0, 0, 0.04f * scale);
    for (size_t i = 0; i < t.grasps.size(); ++i) {
      const StaticGrasp& g = t.grasps[i];
      const StaticGrasp& from = grasps[static_cast<size_t>(t.source_grasp[i])];
      const PosedHand posed = pose_hand(hand, grasp_hand_pose(g));
      const GraspQuality m =
          measure_grasp(q, TriangleMesh(posed.verts, hand.faces), fingers, GraspQualityOptions());
      EXPECT_LT(m.penetration_depth, 0.002f) << "scale " << scale << " grasp " << i;
      EXPECT_TRUE(m.contact_fingers & kThumbBit) << "scale " << scale << " grasp " << i;
      EXPECT_EQ(m.contact_fingers, g.contact_fingers);
      // The touching fingers are on the resized sphere (analytically), not on the old one.
      for (int f = 0; f < kNumFingers; ++f) {
        if (!(g.contact_fingers & (1u << f))) continue;
        float nearest = 1.0f;
        for (int v = 0; v < hand.num_verts(); ++v)
          if (fingers[v] == f)
            nearest = std::min(nearest, std::abs((posed.verts.row(v).transpose() - centre).norm() -
                                                 0.04f * scale));
        EXPECT_LT(nearest, 0.0025f) << "scale " << scale << " grasp " << i << " finger " << f;
      }
      // Still the grasp it came from: the same type and hand, and of all the source grasps
      // its own is the nearest.
      EXPECT_EQ(g.type, from.type);
      EXPECT_TRUE(g.betas.isApprox(from.betas));
      int nearest = -1;
      float best = 1e9f;
      for (size_t k = 0; k < grasps.size(); ++k) {
        const float d = grasp_distance(hand, g, grasps[k]);
        if (d < best) best = d, nearest = static_cast<int>(k);
      }
      EXPECT_EQ(nearest, t.source_grasp[i]) << "scale " << scale << " grasp " << i;
    }
  }
}

TEST(GraspTransfer, BadInputIsAnError) {
  const HandModel& hand = test::closed_right_hand();
  EXPECT_THROW(transfer_grasps(hand, {}, sphere(), -1.0f, "s", transfer_options(), 1), Error);
  StaticGrasp left;
  left.side = "left";
  EXPECT_THROW(transfer_grasps(hand, {left}, sphere(), 1.1f, "s", transfer_options(), 1), Error);
  EXPECT_TRUE(transfer_grasps(hand, {}, sphere(), 1.1f, "s", transfer_options(), 1).grasps.empty());
}

}  // namespace
}  // namespace gears
