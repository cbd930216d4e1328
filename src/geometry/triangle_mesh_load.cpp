/// @file
/// @brief TriangleMesh::load through io's read_mesh (kept apart so the rest needs no importer).
#include "gears/geometry/triangle_mesh.hpp"

#include "gears/io/sequence_io.hpp"

namespace gears {

namespace {

TriangleMesh validated(MeshData data) {
  TriangleMesh mesh(std::move(data.vertices), std::move(data.faces));
  mesh.validate();
  return mesh;
}

}  // namespace

TriangleMesh TriangleMesh::load(const std::string& path, LengthUnit unit) {
  return validated(read_mesh(path, unit));
}

TriangleMesh TriangleMesh::of_sequence(const std::string& sequence_path, const Sequence& seq) {
  return validated(read_sequence_mesh(sequence_path, seq));
}

}  // namespace gears
