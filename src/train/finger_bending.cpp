/// @file
/// @brief Bent fingers (see the header).
#include "gears/train/finger_bending.hpp"

#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/rotation.hpp"

namespace gears {

Points bend_fingers(const Points& joints, const FingerBends& bends) {
  GEARS_CHECK(joints.rows() == kNumJoints && bends.rows() == kNumJoints,
              "bend_fingers: need 21 joints and 21 bends, got ", joints.rows(), " and ",
              bends.rows());
  Points out = joints;
  for (const auto& chain : kFingerChains) {
    // chain = wrist, knuckle, …, tip: bend at each joint from the knuckle to the last before
    // the tip, turning all joints after it.
    for (size_t i = 1; i + 1 < chain.size(); ++i) {
      const Mat3 R =
          axis_angle_to_matrix(Vec3d(bends.row(chain[i]).transpose().cast<double>())).cast<float>();
      const Vec3 pivot = out.row(chain[i]).transpose();
      for (size_t j = i + 1; j < chain.size(); ++j)
        out.row(chain[j]) = (pivot + R * (out.row(chain[j]).transpose() - pivot)).transpose();
    }
  }
  return out;
}

}  // namespace gears
