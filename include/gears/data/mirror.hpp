/// @file
/// @brief Left hands by mirroring x (DESIGN §3): points, rotations, meshes, hand parameters and
/// whole sequences, as in the GEARS and TOCH preprocessing.
#pragma once

#include <string>

#include "gears/core/sequence.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// Every row (x, y, z) → (−x, y, z); #N by 3.
Points mirror_points(const Points& p);
/// An axis-angle rotation R → M R M with M = diag(−1, 1, 1): (x, y, z) → (x, −y, −z).
Vec3 mirror_axis_angle(const Vec3& aa);
/// Every row of #N by 3 axis-angles mirrored.
Points mirror_axis_angles(const Points& aa);
/// 45 (or any multiple of 3) local joint rotations mirrored.
Eigen::VectorXf mirror_pose(const Eigen::VectorXf& pose);
/// The mesh mirrored in x with faces reversed, so normals still point out.
TriangleMesh mirror_mesh(const TriangleMesh& mesh);

/// The translation of the mirrored hand: the source hand's wrist w = J0_src(β) + transl goes to
/// M w, and the target model pivots about its own rest wrist J0_tgt(β), so
/// transl' = M (J0_src + transl) − J0_tgt. Equals M·transl when the target model is the exact
/// mirror of the source (HandModel::mirrored).
Vec3 mirror_transl(const Vec3& transl, const Eigen::VectorXf& betas, const HandModel& source,
                   const HandModel& target);

/// The mirrored sequence: every position (wrist, object, joints, vertices) mirrored, every
/// rotation R → M R M, hand parameters converted for `target` (the opposite-side model; see
/// mirror_transl), side flipped, an embedded mesh mirrored with reversed faces, and obj_mesh
/// replaced by `mirrored_obj_mesh` (the mirrored mesh file; ignored when empty and the mesh is
/// embedded). `source` is the model of seq.side. Throws gears::Error on a side mismatch.
Sequence mirror_sequence(const Sequence& seq, const HandModel& source, const HandModel& target,
                         const std::string& mirrored_obj_mesh);

/// A static grasp of the mirrored object by the opposite hand (same conventions).
StaticGrasp mirror_grasp(const StaticGrasp& grasp, const HandModel& source,
                         const HandModel& target);

}  // namespace gears
