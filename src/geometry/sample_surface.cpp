/// @file
/// @brief Area-weighted surface sampling by inverse-CDF face selection.
#include "gears/geometry/sample_surface.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "gears/core/error.hpp"

namespace gears {
namespace {

/// Uniform double in [0, 1) from the top 53 bits: exact and the same on every platform.
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

SurfaceSamples sample_surface(const TriangleMesh& mesh, int n, uint64_t seed) {
  GEARS_CHECK(n >= 0, "sample_surface: the sample count must be non-negative, got ", n);
  SurfaceSamples out;
  out.points.resize(n, 3);
  out.normals.resize(n, 3);
  out.face_ids.resize(n);
  if (n == 0) return out;

  const int nf = mesh.num_faces();
  std::vector<double> cdf(static_cast<size_t>(nf));
  double total = 0;
  for (int f = 0; f < nf; ++f) {
    const Vec3d a = mesh.vertices.row(mesh.faces(f, 0)).cast<double>();
    const Vec3d b = mesh.vertices.row(mesh.faces(f, 1)).cast<double>();
    const Vec3d c = mesh.vertices.row(mesh.faces(f, 2)).cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cdf[f] = total;
  }
  GEARS_CHECK(nf > 0 && total > 0 && std::isfinite(total), "sample_surface: the mesh has no ",
              "surface area (", nf, " faces, area ", total, "); give a mesh with triangles");
  const Points normals = mesh.face_normals();

  std::mt19937_64 rng(seed);
  for (int i = 0; i < n; ++i) {
    // upper_bound skips zero-area faces: their cumulative value equals the previous one.
    const double u = uniform01(rng) * total;
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
    const int f = std::min(static_cast<int>(it - cdf.begin()), nf - 1);
    // Uniform point in a triangle: sqrt on the first variable undoes the density growth
    // towards the base (barycentrics 1-√r1, √r1(1-r2), √r1·r2).
    const double s = std::sqrt(uniform01(rng));
    const double r2 = uniform01(rng);
    const double wa = 1 - s, wb = s * (1 - r2), wc = s * r2;
    const Vec3d a = mesh.vertices.row(mesh.faces(f, 0)).cast<double>();
    const Vec3d b = mesh.vertices.row(mesh.faces(f, 1)).cast<double>();
    const Vec3d c = mesh.vertices.row(mesh.faces(f, 2)).cast<double>();
    out.points.row(i) = (wa * a + wb * b + wc * c).cast<float>().transpose();
    out.normals.row(i) = normals.row(f);
    out.face_ids[i] = f;
  }
  return out;
}

}  // namespace gears
