/// @file
/// @brief Human-readable summaries of the files gears reads (`gears info`).
#pragma once

#include <string>

#include "gears/io/mesh_io.hpp"

namespace gears {

/// File kinds `gears info` knows, chosen by extension (case-insensitive).
enum class FileKind { kNpz, kNpy, kMesh, kJson, kCheckpoint, kUnknown };
/// .npz, .npy, .json, .ckpt, or a mesh extension read_mesh accepts (obj, ply, stl, off, gltf,
/// glb).
FileKind file_kind(const std::string& path);

/// One line per key: name, dtype, shape, and the value for 0-d arrays, short strings and arrays
/// of at most 4 numbers; refused entries show why. Throws gears::Error on an unreadable file.
std::string describe_npz(const std::string& path);
/// The same for a single .npy array.
std::string describe_npy(const std::string& path);
/// Vertex and face counts, bounding-box extent (metres), surface area and read_mesh warnings.
std::string describe_mesh(const std::string& path, const MeshData& mesh);
/// Top-level keys of a JSON file with their types (and values when short).
std::string describe_json(const std::string& path);

/// A gears checkpoint (nn/checkpoint.hpp) read without LibTorch: the size of its tensors, the
/// config it was built with as dotted keys (docs/CONFIG.md's names) and its training metadata
/// (dataset, epoch, validation MPJPE). Throws gears::Error for a file that is not one.
std::string describe_checkpoint(const std::string& path);

/// A .glb written by gears (gltf_export.hpp, `gears export`): frames and fps, each object, hand
/// (morph targets or a rig, with its joints) and marker track, and the per-frame figures with
/// their largest value and its frame. Empty for a .glb gears did not write (a plain mesh) and
/// for any other extension. Throws gears::Error for a .glb that is not a binary glTF.
std::string describe_gears_glb(const std::string& path);

/// The frame count a .glb written by gears records, or -1 for a .glb gears did not write.
/// Reads the JSON chunk alone. Throws gears::Error for a file that is not a binary glTF.
int gears_glb_frames(const std::string& path);

/// Total triangle area in m² of #V by 3 vertices and #F by 3 faces.
double surface_area(const Points& vertices, const Faces& faces);

}  // namespace gears
