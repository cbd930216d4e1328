/// @file
/// @brief Primitive generators: icosphere, box, cylinder.
#include "gears/geometry/primitives.hpp"

#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "gears/core/error.hpp"

namespace gears {
namespace {

/// Builds a mesh of a convex shape that contains the origin, turning every face so that its
/// normal points away from the origin: generators then need not get each winding right.
TriangleMesh convex_mesh(const std::vector<Vec3d>& v, const std::vector<Eigen::Vector3i>& f) {
  TriangleMesh m;
  m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.vertices.row(i) = v[i].cast<float>().transpose();
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) {
    const Vec3d& a = v[f[i][0]];
    const Vec3d& b = v[f[i][1]];
    const Vec3d& c = v[f[i][2]];
    const bool outward = (b - a).cross(c - a).dot(a + b + c) > 0;
    m.faces.row(i) << f[i][0], outward ? f[i][1] : f[i][2], outward ? f[i][2] : f[i][1];
  }
  return m;
}

}  // namespace

TriangleMesh icosphere(float radius, int subdivisions) {
  GEARS_CHECK(radius > 0, "icosphere: radius must be positive, got ", radius);
  GEARS_CHECK(subdivisions >= 0 && subdivisions <= 8,
              "icosphere: subdivisions must be in [0, 8], got ", subdivisions);
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3d> v = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                          {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                          {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;  // shared edges get one midpoint
    auto mid = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> g;
    g.reserve(f.size() * 4);
    for (const auto& t : f) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      g.push_back({t[0], ab, ca});
      g.push_back({t[1], bc, ab});
      g.push_back({t[2], ca, bc});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  for (auto& p : v) p *= radius;
  return convex_mesh(v, f);
}

TriangleMesh box(const Vec3& extents) {
  GEARS_CHECK((extents.array() > 0).all(), "box: extents must be positive, got ",
              extents.transpose());
  const Vec3d h = extents.cast<double>() / 2;
  std::vector<Vec3d> v;
  for (int i = 0; i < 8; ++i) {
    v.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  }
  // Two triangles per side; the corner bits select the side (bit axis fixed, other two vary).
  std::vector<Eigen::Vector3i> f;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = 1 << ((axis + 1) % 3), w = 1 << ((axis + 2) % 3);
    for (int side = 0; side < 2; ++side) {
      const int base = side ? (1 << axis) : 0;
      f.push_back({base, base | u, base | u | w});
      f.push_back({base, base | u | w, base | w});
    }
  }
  return convex_mesh(v, f);
}

TriangleMesh cylinder(float radius, float height, int segments) {
  GEARS_CHECK(radius > 0 && height > 0,
              "cylinder: radius and height must be positive, got r=", radius, " h=", height);
  GEARS_CHECK(segments >= 3, "cylinder: needs at least 3 segments, got ", segments);
  const double kPi = 3.14159265358979323846;
  std::vector<Vec3d> v;
  for (int ring = 0; ring < 2; ++ring) {
    const double z = ring ? height / 2.0 : -height / 2.0;
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * kPi * s / segments;
      v.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
  }
  const int bottom = static_cast<int>(v.size());
  v.emplace_back(0, 0, -height / 2.0);
  v.emplace_back(0, 0, height / 2.0);
  std::vector<Eigen::Vector3i> f;
  for (int s = 0; s < segments; ++s) {
    const int n = (s + 1) % segments;
    f.push_back({s, n, segments + n});
    f.push_back({s, segments + n, segments + s});
    f.push_back({bottom, s, n});
    f.push_back({bottom + 1, segments + s, segments + n});
  }
  return convex_mesh(v, f);
}

}  // namespace gears
