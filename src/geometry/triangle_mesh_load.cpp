/// @file
/// @brief TriangleMesh::load through io's read_mesh (kept apart so the rest needs no importer).
#include "gears/geometry/triangle_mesh.hpp"

namespace gears {

TriangleMesh TriangleMesh::load(const std::string& path, LengthUnit unit) {
  MeshData data = read_mesh(path, unit);
  TriangleMesh mesh(std::move(data.vertices), std::move(data.faces));
  mesh.validate();
  return mesh;
}

}  // namespace gears
