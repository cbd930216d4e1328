/// @file
/// @brief Shared fixtures of the sequence and dataset tests: a closed hand, a box object and
/// a hand-made grasp of it (until synthesised grasps are used).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/grasp_synthesis.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/open_hand.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears::test {

/// The shipped open right hand when generated, else the generator's output (cached).
inline const HandModel& closed_right_hand() {
  static const HandModel hand = [] {
    const std::string p = std::string(GEARS_SOURCE_DIR) + "/assets/hands/open_right.npz";
    if (std::filesystem::exists(p)) return HandModel::load(p);
    return make_open_hand();
  }();
  return hand;
}

/// A box of the given extents resting on z = 0, centred in x and y.
inline TriangleMesh resting_box(const Vec3& extents) {
  TriangleMesh m = box(extents);
  m.vertices.col(2).array() += extents.z() / 2;
  return m;
}

/// A hand over the top face of `object` (palm down), its lowest vertex `gap` above the top and
/// its vertex centroid over the object's centre; pose = the model's mean pose flexed a little.
inline StaticGrasp grasp_from_above(const HandModel& model, const TriangleMesh& object, float gap,
                                    const Vec3& orient = Vec3(M_PI / 2, 0, 0)) {
  StaticGrasp g;
  g.object = "box";
  g.side = model.side;
  g.betas = Eigen::VectorXf::Zero(model.num_betas());
  g.orient = orient;
  g.pose = Eigen::VectorXf::Zero(45);
  for (int k = 0; k < 12; ++k) g.pose[3 * k + 2] = 0.2f;
  const Points v = pose_hand(model, grasp_hand_pose(g)).verts;  // transl still zero
  const Eigen::AlignedBox3f ob = object.bounding_box();
  const Vec3 c = v.colwise().mean().transpose();
  g.transl = Vec3(ob.center().x() - c.x(), ob.center().y() - c.y(),
                  ob.max().z() + gap - v.col(2).minCoeff());
  return g;
}

/// Posed vertices of grasp-like parameters.
inline PosedHand pose_params(const HandModel& model, const Eigen::VectorXf& betas,
                             const Vec3& orient, const Eigen::VectorXf& pose, const Vec3& transl) {
  return pose_hand(model, make_hand_pose(betas, orient, pose, transl));
}

/// A cheap GraspSource (MakeDataOptions::grasp_source): `count` hands over the object's top,
/// each turned 0.8 rad further about z, the lowest hand vertex 1 mm into the top over the
/// object's centre, so that clips of them are in contact.
inline std::vector<StaticGrasp> grasps_touching_the_top(const HandModel& h,
                                                        const TriangleMesh& object,
                                                        const std::string& object_name, int count,
                                                        uint64_t, GraspSynthesisStats* stats) {
  std::vector<StaticGrasp> grasps;
  for (int i = 0; i < count; ++i) {
    const Mat3d R = Eigen::AngleAxisd(0.8 * i, Vec3d::UnitZ()).toRotationMatrix() *
                    Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitX()).toRotationMatrix();
    StaticGrasp g = grasp_from_above(h, object, 0.0f, matrix_to_axis_angle(R).cast<float>());
    const Points v = pose_params(h, g.betas, g.orient, g.pose, g.transl).verts;
    Eigen::Index low;
    v.col(2).minCoeff(&low);
    const Eigen::AlignedBox3f ob = object.bounding_box();
    g.transl += Vec3(ob.center().x() - v(low, 0), ob.center().y() - v(low, 1),
                     ob.max().z() - 0.001f - v(low, 2));
    g.object = object_name;
    g.contact_fingers = kThumbBit | kIndexBit | kMiddleBit;
    grasps.push_back(g);
  }
  if (stats) stats->tried += count;
  return grasps;
}

}  // namespace gears::test
