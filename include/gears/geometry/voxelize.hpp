/// @file
/// @brief Solid voxelisation by z-scanline parity, and the intersection volume of two solids.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "gears/geometry/mesh_query.hpp"

namespace gears {

/// Occupancy of a regular grid of cubic voxels: voxel (i, j, k) spans
/// origin + pitch·[i, i+1] × [j, j+1] × [k, k+1] and is occupied when its centre is inside.
struct VoxelGrid {
  /// Minimum corner of voxel (0, 0, 0), metres.
  Vec3d origin = Vec3d::Zero();
  /// Voxel side, metres.
  double pitch = 0;
  /// Number of voxels along x, y, z.
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  /// dims.prod() flags, x fastest: index (k·ny + j)·nx + i.
  std::vector<uint8_t> occupancy;

  long index(int i, int j, int k) const {
    return (static_cast<long>(k) * dims.y() + j) * dims.x() + i;
  }
  bool occupied(int i, int j, int k) const { return occupancy[index(i, j, k)] != 0; }
  Vec3d centre(int i, int j, int k) const {
    return origin + pitch * Vec3d(i + 0.5, j + 0.5, k + 0.5);
  }
  /// Number of occupied voxels.
  long count() const;
  /// Occupied volume, count · pitch³, m³.
  double volume() const;
};

/// Inside flags at the points first + pitch·(i, j, k), 0 ≤ (i, j, k) < dims, x fastest. One ray
/// per (i, j) column along +z: a point is inside when the ray from below the mesh crosses the
/// surface an odd number of times before it (parity along one scanline). A column with an odd
/// total number of crossings passed through a hole or a seam; its points fall back to
/// MeshQuery::is_inside, the multi-ray vote. Runs on up to two threads.
std::vector<uint8_t> solid_occupancy(const MeshQuery& mesh, const Vec3d& first, double pitch,
                                     const Eigen::Vector3i& dims);

/// Voxelises the solid bounded by a mesh with voxels of side pitch. The grid covers the mesh's
/// bounding box (intersected with clip if given). Without lattice_origin the voxel boundaries
/// start at the bounding box minimum; with it, voxel corners lie on lattice_origin + pitch·ℤ³,
/// so grids of different meshes built with the same lattice_origin and pitch line up voxel for
/// voxel (what intersection_volume needs). Throws gears::Error for pitch ≤ 0 or a grid of more
/// than 2^31 voxels.
VoxelGrid voxelize(const MeshQuery& mesh, double pitch,
                   const std::optional<Vec3d>& lattice_origin = std::nullopt,
                   const std::optional<Eigen::AlignedBox3d>& clip = std::nullopt);
/// As above, building the MeshQuery first.
VoxelGrid voxelize(const TriangleMesh& mesh, double pitch,
                   const std::optional<Vec3d>& lattice_origin = std::nullopt,
                   const std::optional<Eigen::AlignedBox3d>& clip = std::nullopt);

/// Volume (m³) of the voxels occupied in both grids. The grids must share pitch and lattice
/// (origins differ by whole voxels); throws gears::Error otherwise.
double intersection_volume(const VoxelGrid& a, const VoxelGrid& b);
/// Intersection volume (m³) of two solids, voxelised in a common grid of side pitch over the
/// overlap of their bounding boxes (the IV metric of paper §4.2 with pitch 5 mm).
double intersection_volume(const MeshQuery& a, const MeshQuery& b, double pitch);
/// As above, building the MeshQuery objects first.
double intersection_volume(const TriangleMesh& a, const TriangleMesh& b, double pitch);

}  // namespace gears
