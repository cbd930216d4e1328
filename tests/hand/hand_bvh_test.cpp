/// @file
/// @brief BVH export: the file read back by BVH's rules (offsets, channel order, Z X Y Euler
/// angles, y up, centimetres) poses the joints where pose_hand puts them.
#include "gears/hand/hand_bvh.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {
namespace {

/// A parsed BVH: each joint's name, parent, offset and channels, end sites, and the motion.
struct Bvh {
  struct Joint {
    std::string name;
    int parent = -1;
    Vec3d offset = Vec3d::Zero();
    std::vector<std::string> channels;
    bool end_site = false;
  };
  std::vector<Joint> joints;
  std::vector<std::vector<double>> frames;
  double frame_time = 0;

  explicit Bvh(const std::string& text) {
    std::istringstream in(text);
    std::string tok;
    std::vector<int> stack;
    in >> tok;
    EXPECT_EQ(tok, "HIERARCHY");
    while (in >> tok && tok != "MOTION") {
      if (tok == "ROOT" || tok == "JOINT" || tok == "End") {
        Joint j;
        in >> j.name;  // "Site" for an end site
        j.end_site = tok == "End";
        j.parent = stack.empty() ? -1 : stack.back();
        joints.push_back(j);
      } else if (tok == "{") {
        stack.push_back(static_cast<int>(joints.size()) - 1);
      } else if (tok == "}") {
        stack.pop_back();
      } else if (tok == "OFFSET") {
        Vec3d& o = joints.back().offset;
        in >> o.x() >> o.y() >> o.z();
      } else if (tok == "CHANNELS") {
        int n = 0;
        in >> n;
        joints.back().channels.resize(static_cast<size_t>(n));
        for (auto& c : joints.back().channels) in >> c;
      }
    }
    int count = 0;
    in >> tok >> count >> tok >> tok >> frame_time;  // "Frames: T", "Frame Time: dt"
    size_t width = 0;
    for (const auto& j : joints) width += j.channels.size();
    for (int f = 0; f < count; ++f) {
      std::vector<double> v(width);
      for (double& x : v) in >> x;
      frames.push_back(v);
    }
  }

  /// World positions of every joint (end sites included) at frame f, by BVH's rules: each
  /// joint's transform is its parent's, then its offset (plus the position channels), then
  /// its rotation channels in the order listed.
  std::vector<Vec3d> pose(int f) const {
    std::vector<Eigen::Affine3d> world(joints.size());
    std::vector<Vec3d> out;
    size_t at = 0;
    for (size_t i = 0; i < joints.size(); ++i) {
      const Joint& j = joints[i];
      Eigen::Affine3d local = Eigen::Affine3d::Identity();
      local.translate(j.offset);
      for (const auto& c : j.channels) {
        const double v = frames[static_cast<size_t>(f)][at++];
        const double r = v * M_PI / 180.0;
        if (c == "Xposition") local.translation().x() += v;
        if (c == "Yposition") local.translation().y() += v;
        if (c == "Zposition") local.translation().z() += v;
        if (c == "Xrotation") local.rotate(Eigen::AngleAxisd(r, Vec3d::UnitX()));
        if (c == "Yrotation") local.rotate(Eigen::AngleAxisd(r, Vec3d::UnitY()));
        if (c == "Zrotation") local.rotate(Eigen::AngleAxisd(r, Vec3d::UnitZ()));
      }
      world[i] = j.parent < 0 ? local : world[static_cast<size_t>(j.parent)] * local;
      out.push_back(world[i].translation());
    }
    return out;
  }
};

/// The largest distance (cm) of the BVH's joints and of its end sites from pose_hand's joints
/// and fingertips, over every frame.
void bvh_error(const Bvh& bvh, const HandModel& m, const Sequence& s, double& worst_joint,
               double& worst_tip) {
  const int T = static_cast<int>(s.hand_pose.rows());
  const HandMotion truth =
      pose_hand_motion(m, s.hand_betas, s.hand_orient, s.hand_pose, s.hand_transl);
  for (int t = 0; t < T; ++t) {
    const std::vector<Vec3d> p = bvh.pose(t);
    for (size_t i = 0; i < p.size(); ++i) {
      // Which gears joint: a named joint, or the tip whose parent is this end site's.
      int k = -1;
      if (!bvh.joints[i].end_site) {
        for (int n = 0; n < kNumSkinJoints; ++n)
          if (bvh.joints[i].name == kJointNames[size_t(n)]) k = n;
      } else {
        const std::string& parent = bvh.joints[size_t(bvh.joints[i].parent)].name;
        for (int n = kNumSkinJoints; n < kNumJoints; ++n)
          if (kJointNames[size_t(kJointParents[size_t(n)])] == parent) k = n;
      }
      ASSERT_GE(k, 0) << bvh.joints[i].name;
      const Vec3d z_up = truth.joints.block<1, 3>(t, 3 * k).transpose().cast<double>();
      const Vec3d want(z_up.x() * 100, z_up.z() * 100, -z_up.y() * 100);  // y up, cm
      const double d = (p[i] - want).norm();
      (k < kNumSkinJoints ? worst_joint : worst_tip) =
          std::max(k < kNumSkinJoints ? worst_joint : worst_tip, d);
    }
  }
}

TEST(HandBvh, ReadBackItPosesTheJointsAsPoseHand) {
  for (const std::string side : {"right", "left"}) {
    const HandModel m = load_hand_or_default("", side);
    const int T = 6;
    Sequence s;
    s.fps = 30;
    s.hand_betas = Eigen::VectorXf::Constant(m.num_betas(), 0.4f);
    s.hand_orient.resize(T, 3);
    s.hand_pose.resize(T, 45);
    s.hand_transl.resize(T, 3);
    for (int t = 0; t < T; ++t) {
      const float a = 0.3f * static_cast<float>(t);
      s.hand_orient.row(t) << 0.5f * a, -1.0f + a, 2.0f;  // through large turns
      for (int i = 0; i < 45; ++i)
        s.hand_pose(t, i) = (i % 3 == 2 ? 0.8f : 0.15f) * a * (i % 2 ? 1.0f : -1.0f);
      s.hand_transl.row(t) << 0.1f * a, 0.3f, -0.02f * a;
    }
    const Bvh bvh(hand_bvh(m, s));
    ASSERT_EQ(bvh.frames.size(), size_t(T)) << side;
    EXPECT_NEAR(bvh.frame_time, 1.0 / 30.0, 1e-8);
    ASSERT_EQ(bvh.joints.size(), size_t(kNumJoints)) << side;  // 16 joints and 5 end sites
    EXPECT_EQ(bvh.joints[0].name, kJointNames[0]);
    EXPECT_EQ(bvh.joints[0].channels.size(), 6u);

    double worst_joint = 0, worst_tip = 0;
    bvh_error(bvh, m, s, worst_joint, worst_tip);
    EXPECT_LT(worst_joint, 1e-4) << side;  // cm: float rounding
    // A tip is a skinned vertex, partly weighted to the joint before; the end site rides
    // rigidly on the finger's last joint: 0.8 mm off at most on these bends.
    EXPECT_LT(worst_tip, 0.1) << side;
  }
}

TEST(HandBvh, AGimbalLockedWristStillPosesRight) {
  // A wrist turned by ±90° about x is x = ±90° in BVH's Z X Y angles, where only z ± y is
  // defined: the angles written there must still pose the hand. (Rounding leaves these
  // rotations a hair off the singular one, so this does not reach hand_bvh's exact-lock branch.)
  const HandModel m = load_hand_or_default("", "right");
  Sequence s;
  s.fps = 30;
  s.hand_orient.resize(3, 3);
  s.hand_orient << M_PI / 2, 0, 0, -M_PI / 2, 0, 0, M_PI / 2, 0.3f, 0;
  s.hand_pose = MatrixXfR::Constant(3, 45, 0.2f);
  s.hand_transl = Points::Zero(3, 3);
  const Bvh bvh(hand_bvh(m, s));
  double worst_joint = 0, worst_tip = 0;
  bvh_error(bvh, m, s, worst_joint, worst_tip);
  EXPECT_LT(worst_joint, 1e-3);  // cm
}

TEST(HandBvh, NeedsTheHandsParameters) {
  Sequence s;
  s.fps = 30;
  EXPECT_THROW(hand_bvh(load_hand_or_default("", "right"), s), Error);
}

}  // namespace
}  // namespace gears
