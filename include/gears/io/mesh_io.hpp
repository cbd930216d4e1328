/// @file
/// @brief Triangle mesh import (assimp) and export (OBJ, PLY), in metres.
#pragma once

#include <string>
#include <vector>

#include "gears/core/types.hpp"

namespace gears {

/// The length unit a mesh file is written in (DESIGN §3: gears works in metres).
enum class LengthUnit { kMetre, kCentimetre, kMillimetre };

/// "m" | "cm" | "mm", else gears::Error.
LengthUnit parse_length_unit(const std::string& s);
/// Metres per unit: 1, 0.01 or 0.001.
double metres_per_unit(LengthUnit unit);

/// A loaded triangle mesh.
struct MeshData {
  Points vertices;                    ///< #V by 3, metres
  Faces faces;                        ///< #F by 3, indices into vertices
  std::vector<std::string> warnings;  ///< what read_mesh repaired or suspects (also logged)
};

/// Reads OBJ, PLY (ascii/binary), STL (ascii/binary), OFF, glTF/GLB; all meshes of the file
/// merged (node transforms applied), vertices welded by position (assimp
/// JoinIdenticalVertices, Triangulate, then exact-position welding across meshes), converted
/// to metres.
/// Throws gears::Error naming the file when it is missing or unreadable, has no triangles, has
/// NaN/Inf coordinates or out-of-range indices. Degenerate faces (repeated index or zero area)
/// and unreferenced vertices are removed with a warning; a warning also flags an extent
/// (largest bounding-box side) above 2 m or below 5 mm, which suggests another unit.
MeshData read_mesh(const std::string& path, LengthUnit unit = LengthUnit::kMetre);

/// True for the extensions gears reads as meshes (.obj .ply .stl .off .gltf .glb, any case).
bool is_mesh_file(const std::string& path);

/// The object a mesh file holds, by name: the file's stem, or for the generic file names of scan
/// sets (textured, nontextured, model, model_normalized, mesh) the folder's name, skipping the
/// generic folders too ("YCB/025_mug/google_16k/textured.obj" → "025_mug").
std::string object_name_of_mesh(const std::string& path);

/// Writes OBJ (ascii) or PLY (binary little-endian) by extension, atomically.
/// #V by 3 vertices, #F by 3 faces. Throws gears::Error on another extension, NaN/Inf vertices
/// or out-of-range indices.
void write_mesh(const std::string& path, const Points& vertices, const Faces& faces);

}  // namespace gears
