/// @file
/// @brief Sequence files (DESIGN §4): one interaction clip per .npz.
#pragma once

#include <string>

#include "gears/core/sequence.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/npz.hpp"

namespace gears {

/// Reads a sequence .npz and validates it (Sequence::validate). Required keys: fps, side,
/// wrist_pos, wrist_orient, obj_transl, obj_orient, and obj_mesh or obj_verts + obj_faces;
/// the hand keys are optional. `joints`/`joints_init` are (T,21,3) (T×63 also accepted),
/// `verts` (T,V,3), `hand_pose` (T,45) or (T,15,3). Throws gears::Error naming the file, the
/// key and what to do. `obj_mesh` is kept as stored (relative to the file): see
/// resolve_obj_mesh.
Sequence read_sequence(const std::string& path);
/// Validates and writes atomically; joints and verts are stored (T,21,3) and (T,V,3).
void write_sequence(const std::string& path, const Sequence& seq, bool compress = true);

/// The same conversions without files; `npz.source()` names the file in messages.
Sequence sequence_from_npz(const Npz& npz);
Npz sequence_to_npz(const Sequence& seq);

/// The absolute path of the sequence's object mesh: obj_mesh taken relative to the folder of
/// `sequence_path` (an absolute obj_mesh is returned as is). Throws when obj_mesh is empty.
std::string resolve_obj_mesh(const std::string& sequence_path, const Sequence& seq);
/// The sequence's object mesh in metres: the embedded obj_verts/obj_faces, else the obj_mesh
/// file (resolve_obj_mesh) read in its obj_mesh_unit. Throws as read_mesh does.
MeshData read_sequence_mesh(const std::string& sequence_path, const Sequence& seq);
/// `mesh_path` expressed relative to the folder of `sequence_path`, for Sequence::obj_mesh.
std::string relative_mesh_path(const std::string& mesh_path, const std::string& sequence_path);

}  // namespace gears
