// append_frames: a sequence grown from pieces equals the whole, and mismatched pieces are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gears/core/error.hpp"
#include "gears/core/sequence.hpp"

namespace gears {
namespace {

/// T frames whose every per-frame key holds the frame index plus a key-specific offset.
Sequence frames(int from, int T, bool hand) {
  Sequence s;
  s.fps = 24.0;
  s.obj_mesh = "mug.obj";
  auto fill = [&](auto& m, int cols, float offset) {
    m.resize(T, cols);
    for (int t = 0; t < T; ++t) m.row(t).setConstant(float(from + t) + offset);
  };
  fill(s.obj_transl, 3, 0.1f);
  fill(s.obj_orient, 3, 0.2f);
  fill(s.wrist_pos, 3, 0.3f);
  fill(s.wrist_orient, 3, 0.4f);
  fill(s.joints, 63, 0.5f);
  s.hand_betas = Eigen::VectorXf::Constant(10, 0.25f);
  if (hand) {
    fill(s.hand_orient, 3, 0.6f);
    fill(s.hand_pose, 45, 0.7f);
    fill(s.hand_transl, 3, 0.8f);
  }
  return s;
}

TEST(Sequence, AppendedPiecesEqualTheWhole) {
  const Sequence whole = frames(0, 7, true);
  Sequence grown;
  grown.fps = 30.0;  // the sequence's own, kept
  grown.obj_mesh = "cup.obj";
  for (const auto& [from, T] : {std::pair{0, 3}, std::pair{3, 0}, std::pair{3, 4}})
    append_frames(grown, frames(from, T, true));
  ASSERT_EQ(grown.num_frames(), 7);
  EXPECT_EQ(grown.obj_transl, whole.obj_transl);
  EXPECT_EQ(grown.wrist_orient, whole.wrist_orient);
  EXPECT_EQ(grown.joints, whole.joints);
  EXPECT_EQ(grown.hand_pose, whole.hand_pose);
  EXPECT_EQ(grown.hand_transl, whole.hand_transl);
  EXPECT_EQ(grown.verts.rows(), 0);
  EXPECT_EQ(grown.obj_mesh, "cup.obj");
  EXPECT_DOUBLE_EQ(grown.fps, 30.0);
  EXPECT_EQ(grown.hand_betas, whole.hand_betas);  // taken from the first piece: it had none
}

TEST(Sequence, AppendingAPieceWithoutTheHandIsRefused) {
  Sequence s = frames(0, 3, true);
  try {
    append_frames(s, frames(3, 2, false));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'hand_orient'"), std::string::npos) << e.what();
  }
}

/// What validate() says of `s`, or "" when it takes it.
std::string validation_error(const Sequence& s) {
  try {
    s.validate("clip.npz");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Sequence, APositionBeyondAKilometreIsRefusedNamingKeyAndFrame) {
  Sequence s = frames(0, 4, false);
  EXPECT_EQ(validation_error(s), "");
  s.wrist_pos(2, 1) = 1e20f;  // finite, but the sensors' nearest-point queries overflow on it
  EXPECT_NE(validation_error(s).find("key 'wrist_pos' has a coordinate of 1e+20 m at frame 2"),
            std::string::npos)
      << validation_error(s);
  s = frames(0, 4, false);
  s.obj_transl(3, 0) = -2.0e3f;
  EXPECT_NE(validation_error(s), "");
  s.obj_transl(3, 0) = -999.0f;  // within the bound
  EXPECT_EQ(validation_error(s), "");
  // The hand's keys too (an export of them crashed Embree), with the coordinate's sign.
  s.joints(1, 40) = -5e3f;
  EXPECT_NE(validation_error(s).find("key 'joints' has a coordinate of -5000 m at frame 1"),
            std::string::npos)
      << validation_error(s);
  // A NaN is named as one, not as a coordinate out of bounds.
  s.joints(1, 40) = std::nanf("");
  EXPECT_NE(validation_error(s).find("key 'joints' has a NaN or Inf at frame 1"), std::string::npos)
      << validation_error(s);
  EXPECT_TRUE(is_plausible_position(Vec3d(kMaxSceneCoordinate, 0, 0)));
  EXPECT_FALSE(is_plausible_position(Vec3d(0, 0, 1.01 * kMaxSceneCoordinate)));
  EXPECT_FALSE(is_plausible_position(Vec3d(0, std::nan(""), 0)));
}

}  // namespace
}  // namespace gears
