/// @file
/// @brief One hand–object interaction clip in memory, mirroring the sequence file (DESIGN §4).
#pragma once

#include <string>

#include "gears/core/trajectory.hpp"
#include "gears/core/types.hpp"

namespace gears {

/// An interaction clip. The inputs (object and wrist trajectories, object mesh) are always
/// present; the hand keys are filled in ground truth and in synthesis output.
/// All per-frame arrays have T rows.
struct Sequence {
  double fps = 30.0;
  std::string side = "right";       ///< "right" or "left"
  std::string obj_mesh;             ///< mesh path relative to the sequence file; empty if embedded
  std::string obj_mesh_unit = "m";  ///< length unit of the obj_mesh file: "m", "cm" or "mm"
  Points obj_verts;                 ///< #N by 3 embedded template vertices (optional)
  Faces obj_faces;                  ///< #M by 3 embedded template faces (optional)
  Points obj_transl;                ///< #T by 3
  Points obj_orient;                ///< #T by 3 axis-angle
  Points wrist_pos;                 ///< #T by 3
  Points wrist_orient;              ///< #T by 3 axis-angle

  // Hand (optional): MANO/smplx convention, vertices = LBS(β, θ) + transl.
  Eigen::VectorXf hand_betas;  ///< #S
  Points hand_orient;          ///< #T by 3 axis-angle about the shaped wrist joint
  MatrixXfR hand_pose;         ///< #T by 45: 15 local joint rotations, MANO order
  Points hand_transl;          ///< #T by 3
  MatrixXfR joints;            ///< #T by 63: 21 joints (DESIGN §3 order) flattened
  MatrixXfR joints_init;       ///< #T by 63: initial joints of synthesis (optional)
  MatrixXfR verts;             ///< #T by 3V: hand vertices (optional)

  int num_frames() const { return static_cast<int>(wrist_pos.rows()); }
  bool has_hand_pose() const { return hand_pose.rows() > 0; }
  bool has_joints() const { return joints.rows() > 0; }
  bool has_embedded_mesh() const { return obj_verts.rows() > 0; }

  /// The 21 joints of frame t as #21 by 3.
  Points joints_at(int t) const;
  /// Stores #21 by 3 joints as frame t (resizing `joints` to num_frames() rows if empty).
  void set_joints_at(int t, const Points& j21);

  Trajectory object_trajectory() const {
    return Trajectory::from_arrays(obj_transl, obj_orient, fps);
  }
  Trajectory wrist_trajectory() const {
    return Trajectory::from_arrays(wrist_pos, wrist_orient, fps);
  }

  /// Checks lengths, finiteness and side; `where` names the file for the message.
  /// Throws gears::Error naming the key and frame that is wrong.
  void validate(const std::string& where) const;
};

/// The largest coordinate a scene position may have, in metres. Positions are metres (DESIGN
/// §3); at 1 km a float's step is 0.06 mm, and a coordinate far beyond it is a unit mistake
/// or garbage, which the sensors' nearest-point queries cannot take (they overflow).
constexpr double kMaxSceneCoordinate = 1000.0;

/// Whether every coordinate of `p` is finite and within ±kMaxSceneCoordinate.
bool is_plausible_position(const Vec3d& p);

/// The inputs of a clip: the clip without its hand motion (hand_orient, hand_pose,
/// hand_transl, joints, joints_init, verts), and without hand_betas unless `keep_shape`.
Sequence task_of(const Sequence& clip, bool keep_shape = false);

/// `more`'s frames after `seq`'s: every per-frame key (trajectories, hand parameters, joints,
/// vertices) gets `more`'s rows; fps, side and the mesh stay `seq`'s, and so does hand_betas
/// unless `seq` has none. Throws gears::Error when a key has frames in one and none in the
/// other, or the widths differ (vertices of another hand).
void append_frames(Sequence& seq, const Sequence& more);

/// True for the unit names a mesh file may be given in: "m", "cm" or "mm" (obj_mesh_unit).
bool is_mesh_unit(const std::string& unit);

}  // namespace gears
