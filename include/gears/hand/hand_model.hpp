/// @file
/// @brief The immutable loaded hand: a linear-blend-skinning model in MANO's layout
/// (DESIGN §4), so a converted MANO file and the open hand load alike.
#pragma once

#include <array>
#include <string>

#include "gears/core/joints.hpp"
#include "gears/core/types.hpp"

namespace gears {

/// Assets of a skinned hand. Shapes follow the file format of DESIGN §4; V vertices,
/// S shape components.
struct HandModel {
  Points v_template;      ///< #V by 3 rest vertices (zero shape, zero pose)
  Faces faces;            ///< #F by 3, outward-facing, counter-clockwise
  MatrixXfR J_regressor;  ///< 16 by #V: rest joints = J_regressor · shaped vertices
  MatrixXfR weights;      ///< #V by 16 skinning weights, rows sum to 1
  MatrixXfR posedirs;     ///< 3V by 135 pose blend shapes (row 3v+c), may be zero
  MatrixXfR shapedirs;    ///< 3V by S shape blend shapes (row 3v+c)
  std::array<int, kNumSkinJoints> parents{};      ///< kintree parents, −1 for the wrist
  std::array<int, kNumFingers> tip_vertex_ids{};  ///< thumb, index, middle, ring, pinky
  MatrixXfR joint_limits;      ///< 45 by 2 (15 joints × 3 axes, min/max radians), or empty
  MatrixXfR hands_components;  ///< 45 by 45 PCA pose basis, or empty
  Eigen::VectorXf hands_mean;  ///< 45 mean pose, or empty
  std::string side = "right";  ///< "right" or "left"

  int num_verts() const { return static_cast<int>(v_template.rows()); }
  int num_betas() const { return static_cast<int>(shapedirs.cols()); }
  bool has_pca() const { return hands_components.rows() > 0; }
  bool has_joint_limits() const { return joint_limits.rows() > 0; }

  /// Loads a hand file (DESIGN §4); throws gears::Error naming the file and key on bad input.
  static HandModel load(const std::string& path);
  /// Writes the hand file atomically.
  void save(const std::string& path) const;
  /// The opposite hand by mirroring x (DESIGN §3): vertices, blend shapes, faces reversed.
  HandModel mirrored() const;
  /// Checks shapes and values; throws gears::Error naming `where` and the key.
  void validate(const std::string& where) const;
};

/// The hand for `side` ("right" or "left"): the file at `path`, or the shipped open hand
/// (assets/hands/open_<side>.npz) when `path` is empty; mirrored when its side differs.
/// Throws gears::Error when the file is missing or invalid.
HandModel load_hand(const std::string& path, const std::string& side);

}  // namespace gears
