/// @file
/// @brief Scanline-parity solid occupancy, voxel grids and voxel intersection volume.
#include "gears/geometry/voxelize.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gears/core/error.hpp"
#include "parallel.hpp"

namespace gears {

long VoxelGrid::count() const {
  return std::accumulate(occupancy.begin(), occupancy.end(), 0L,
                         [](long s, uint8_t v) { return s + (v != 0); });
}

double VoxelGrid::volume() const {
  return static_cast<double>(count()) * pitch * pitch * pitch;
}

std::vector<uint8_t> solid_occupancy(const MeshQuery& mesh, const Vec3d& first, double pitch,
                                     const Eigen::Vector3i& dims) {
  GEARS_CHECK(pitch > 0, "solid_occupancy: pitch must be positive, got ", pitch);
  GEARS_CHECK((dims.array() >= 0).all(), "solid_occupancy: negative grid size ", dims.transpose());
  const long nx = dims.x(), ny = dims.y(), nz = dims.z();
  std::vector<uint8_t> occ(static_cast<size_t>(nx * ny * nz), 0);
  if (occ.empty() || mesh.mesh().num_faces() == 0) return occ;

  const Eigen::AlignedBox3d bb = mesh.mesh().bounding_box().cast<double>();
  // Start every ray a little below both the mesh and the first row, so it sees every crossing.
  const double z0 = std::min(bb.min().z(), first.z()) - pitch - 1e-3 * bb.diagonal().norm();
  detail::parallel_for(nx * ny, 16, [&](long b, long e) {
    for (long col = b; col < e; ++col) {
      const long i = col % nx, j = col / nx;
      const double x = first.x() + pitch * i, y = first.y() + pitch * j;
      if (x < bb.min().x() || x > bb.max().x() || y < bb.min().y() || y > bb.max().y()) continue;
      const Vec3 origin(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z0));
      const std::vector<RayHit> hits = mesh.ray_hits(origin, Vec3(0, 0, 1));
      if (hits.empty()) continue;
      if (hits.size() % 2 == 1) {
        // An odd count means the ray got in without getting out (a hole) or the reverse: its
        // parities are not trustworthy, so ask the multi-direction vote point by point.
        for (long k = 0; k < nz; ++k) {
          const double z = first.z() + pitch * k;
          if (z < bb.min().z() || z > bb.max().z()) continue;
          occ[static_cast<size_t>((k * ny + j) * nx + i)] =
              mesh.is_inside(Vec3(origin.x(), origin.y(), static_cast<float>(z)));
        }
        continue;
      }
      size_t h = 0;
      for (long k = 0; k < nz; ++k) {
        const double t = first.z() + pitch * k - z0;
        while (h < hits.size() && hits[h].t < t) ++h;
        occ[static_cast<size_t>((k * ny + j) * nx + i)] = h % 2;
      }
    }
  });
  return occ;
}

VoxelGrid voxelize(const MeshQuery& mesh, double pitch, const std::optional<Vec3d>& lattice_origin,
                   const std::optional<Eigen::AlignedBox3d>& clip) {
  GEARS_CHECK(pitch > 0 && std::isfinite(pitch), "voxelize: pitch must be positive, got ", pitch);
  VoxelGrid g;
  g.pitch = pitch;
  if (mesh.mesh().num_faces() == 0) return g;
  Eigen::AlignedBox3d box = mesh.mesh().bounding_box().cast<double>();
  if (clip) box = box.intersection(*clip);
  if (box.isEmpty()) return g;
  const Vec3d lattice = lattice_origin.value_or(box.min());
  // Whole voxels from the one holding box.min() to the one holding box.max().
  const Eigen::Array3d lo = ((box.min() - lattice) / pitch).array().floor();
  Eigen::Array3d hi = ((box.max() - lattice) / pitch).array().ceil();
  hi = hi.max(lo + 1);  // a flat mesh still gets one layer
  const Eigen::Array3d n = hi - lo;
  GEARS_CHECK(n.prod() < 2147483648.0, "voxelize: a pitch of ", pitch, " m over a box of ",
              box.sizes().transpose(), " m needs ", n.prod(), " voxels; use a larger pitch");
  g.origin = lattice + pitch * lo.matrix();
  g.dims = n.cast<int>().matrix();
  g.occupancy = solid_occupancy(mesh, g.origin + Vec3d::Constant(pitch / 2), pitch, g.dims);
  return g;
}

VoxelGrid voxelize(const TriangleMesh& mesh, double pitch,
                   const std::optional<Vec3d>& lattice_origin,
                   const std::optional<Eigen::AlignedBox3d>& clip) {
  return voxelize(MeshQuery(mesh), pitch, lattice_origin, clip);
}

double intersection_volume(const VoxelGrid& a, const VoxelGrid& b) {
  if (a.occupancy.empty() || b.occupancy.empty()) return 0;
  GEARS_CHECK(std::abs(a.pitch - b.pitch) <= 1e-9 * a.pitch,
              "intersection_volume: the grids have different pitches (", a.pitch, " and ", b.pitch,
              " m); voxelise both with the same pitch");
  const Eigen::Array3d shift = (b.origin - a.origin).array() / a.pitch;  // b's offset, voxels
  const Eigen::Array3d rounded = shift.round();
  GEARS_CHECK(((shift - rounded).abs() < 1e-3).all(),
              "intersection_volume: the grids are not on one lattice (origins ",
              a.origin.transpose(), " and ", b.origin.transpose(),
              "); voxelise both with the same lattice_origin");
  const Eigen::Vector3i off = rounded.cast<int>().matrix();  // voxel (i) of b is (i + off) of a
  long both = 0;
  for (int k = std::max(0, -off.z()); k < b.dims.z() && k + off.z() < a.dims.z(); ++k) {
    for (int j = std::max(0, -off.y()); j < b.dims.y() && j + off.y() < a.dims.y(); ++j) {
      for (int i = std::max(0, -off.x()); i < b.dims.x() && i + off.x() < a.dims.x(); ++i) {
        both += b.occupied(i, j, k) && a.occupied(i + off.x(), j + off.y(), k + off.z());
      }
    }
  }
  return static_cast<double>(both) * a.pitch * a.pitch * a.pitch;
}

double intersection_volume(const MeshQuery& a, const MeshQuery& b, double pitch) {
  if (a.mesh().num_faces() == 0 || b.mesh().num_faces() == 0) return 0;
  const Eigen::AlignedBox3d overlap =
      a.mesh().bounding_box().cast<double>().intersection(b.mesh().bounding_box().cast<double>());
  if (overlap.isEmpty()) return 0;
  const Vec3d lattice = overlap.min();
  return intersection_volume(voxelize(a, pitch, lattice, overlap),
                             voxelize(b, pitch, lattice, overlap));
}

double intersection_volume(const TriangleMesh& a, const TriangleMesh& b, double pitch) {
  return intersection_volume(MeshQuery(a), MeshQuery(b), pitch);
}

}  // namespace gears
