#include "gears/hand/hand_bvh.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/rotation.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

namespace {

constexpr double kCentimetres = 100.0;

/// gears' world (z up) into BVH's (y up): (x, y, z) ↦ (x, z, −y), as the .glb's root node.
Mat3d y_up() {
  Mat3d C;
  C << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return C;
}

/// Z, X, Y angles (degrees) with R = Rz(z) Rx(x) Ry(y); x in [−90°, 90°]. At x = ±90° (gimbal
/// lock) only z ± y is defined: y = 0 there.
Vec3d euler_zxy_degrees(const Mat3d& R) {
  const double s = std::clamp(R(2, 1), -1.0, 1.0);
  const double x = std::asin(s);
  const bool locked = std::abs(s) > 1.0 - 1e-12;
  const double y = locked ? 0.0 : std::atan2(-R(2, 0), R(2, 2));
  const double z = locked ? std::atan2(R(1, 0), R(0, 0)) : std::atan2(-R(0, 1), R(1, 1));
  const double deg = 180.0 / M_PI;
  return Vec3d(z * deg, x * deg, y * deg);
}

struct Writer {
  const Points& rest;  ///< 21 rest joints (tips included)
  std::ostringstream out;
  std::vector<int> order;  ///< joints in the order their channels are written

  void vec(const Vec3d& v) {
    out << std::fixed << std::setprecision(6) << v.x() << " " << v.y() << " " << v.z();
  }
  Vec3d offset(int j, int parent) const {
    const Vec3d d = (rest.row(j) - rest.row(parent)).transpose().cast<double>();
    return y_up() * d * kCentimetres;
  }
  void joint(int j, int depth) {
    const std::string pad(2 * static_cast<size_t>(depth), ' ');
    order.push_back(j);
    out << pad << (j == 0 ? "ROOT " : "JOINT ") << kJointNames[size_t(j)] << "\n" << pad << "{\n";
    out << pad << "  OFFSET ";
    vec(j == 0 ? Vec3d::Zero() : offset(j, kJointParents[size_t(j)]));
    out << "\n"
        << pad << "  CHANNELS " << (j == 0 ? "6 Xposition Yposition Zposition " : "3 ")
        << "Zrotation Xrotation Yrotation\n";
    for (int c = 1; c < kNumJoints; ++c) {
      if (kJointParents[size_t(c)] != j) continue;
      if (c < kNumSkinJoints) {
        joint(c, depth + 1);
      } else {
        out << pad << "  End Site\n" << pad << "  {\n" << pad << "    OFFSET ";
        vec(offset(c, j));
        out << "\n" << pad << "  }\n";
      }
    }
    out << pad << "}\n";
  }
};

}  // namespace

std::string hand_bvh(const HandModel& model, const Sequence& seq) {
  GEARS_CHECK(seq.has_hand_pose(), "hand_bvh: the sequence has no hand pose (hand_orient, ",
              "hand_pose, hand_transl); BVH motion needs the hand's parameters");
  const Points rest = rest_skeleton(model, seq.hand_betas);
  GEARS_CHECK(seq.fps > 0, "hand_bvh: fps must be > 0, got ", seq.fps);
  Writer w{rest, {}, {}};
  w.out << "HIERARCHY\n";
  w.joint(0, 0);
  const Mat3d C = y_up();
  const auto T = seq.hand_pose.rows();
  w.out << "MOTION\nFrames: " << T << "\nFrame Time: " << std::setprecision(8) << 1.0 / seq.fps
        << "\n";
  for (Eigen::Index t = 0; t < T; ++t) {
    const Vec3d wrist = (rest.row(0) + seq.hand_transl.row(t)).transpose().cast<double>();
    w.vec(C * wrist * kCentimetres);
    for (int j : w.order) {
      // Joint 0 turns by the hand's orientation, joint j > 0 by its local rotation.
      const Vec3 aa = j == 0 ? Vec3(seq.hand_orient.row(t).transpose())
                             : Vec3(seq.hand_pose.block<1, 3>(t, 3 * (j - 1)).transpose());
      const Mat3d R = axis_angle_to_matrix(aa.cast<double>());
      w.out << " ";
      w.vec(euler_zxy_degrees(C * R * C.transpose()));
    }
    w.out << "\n";
  }
  return w.out.str();
}

}  // namespace gears
