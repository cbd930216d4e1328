/// @file
/// @brief Marching-cubes meshing of implicit shapes.
#include "gears/data/object_mesh.hpp"

#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "gears/core/error.hpp"
#include "gears/geometry/marching_cubes.hpp"

namespace gears {

TriangleMesh mesh_implicit(const ImplicitShape& shape, double pitch) {
  GEARS_CHECK(pitch > 0, "meshing pitch must be positive, got ", pitch);
  const Vec3d lo = shape.box_min - Vec3d::Constant(2 * pitch);
  const Vec3d extent = shape.box_max - shape.box_min + Vec3d::Constant(4 * pitch);
  ScalarGrid grid;
  for (int a = 0; a < 3; ++a) grid.dims[a] = static_cast<int>(std::ceil(extent[a] / pitch)) + 1;
  GEARS_CHECK(static_cast<double>(grid.dims.prod()) < 2e8, "meshing grid of ",
              grid.dims.transpose(), " samples is too large; use a larger pitch");
  grid.origin = lo.cast<float>();
  grid.spacing = static_cast<float>(pitch);
  grid.values.resize(static_cast<size_t>(grid.dims.prod()));

  // Slabs of z on two threads: the field is a pure function, so the result is deterministic.
  auto fill = [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < grid.dims.y(); ++j)
        for (int i = 0; i < grid.dims.x(); ++i) {
          const Vec3d p = lo + pitch * Vec3d(i, j, k);
          grid.values[i + grid.dims.x() * (j + static_cast<size_t>(grid.dims.y()) * k)] =
              static_cast<float>(shape.sdf(p));
        }
  };
  const int nz = grid.dims.z(), mid = nz / 2;
  std::thread worker(fill, 0, mid);
  fill(mid, nz);
  worker.join();

  TriangleMesh mesh;
  marching_cubes(grid, mesh.vertices, mesh.faces);
  GEARS_CHECK(mesh.num_faces() > 0, "the implicit shape has no surface at pitch ", pitch,
              " m; use a finer pitch");
  return mesh;
}

ProceduralObject make_procedural_object(ObjectKind kind, double size, uint64_t seed,
                                        int resolution) {
  GEARS_CHECK(resolution >= 8, "object mesh resolution must be at least 8, got ", resolution);
  ProceduralObject obj;
  obj.kind = kind;
  obj.size = size;
  obj.seed = seed;
  char name[64];
  std::snprintf(name, sizeof name, "%s-%04llu", object_kind_name(kind).c_str(),
                static_cast<unsigned long long>(seed % 10000));
  obj.name = name;
  obj.mesh = mesh_implicit(make_object_shape(kind, size, seed), size / resolution);
  return obj;
}

}  // namespace gears
