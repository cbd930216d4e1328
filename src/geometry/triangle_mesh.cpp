/// @file
/// @brief TriangleMesh derived quantities: normals, areas, bounds, edge topology, volume.
#include "gears/geometry/triangle_mesh.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "gears/core/error.hpp"

namespace gears {
namespace {

Vec3d vertex_d(const TriangleMesh& m, int f, int k) {
  return m.vertices.row(m.faces(f, k)).transpose().cast<double>();
}

/// Cross product of the two edges from corner 0: its norm is twice the face area.
Vec3d face_cross(const TriangleMesh& m, int f) {
  const Vec3d a = vertex_d(m, f, 0);
  return (vertex_d(m, f, 1) - a).cross(vertex_d(m, f, 2) - a);
}

/// One directed half-edge, keyed by its undirected vertex pair so equal edges sort together.
struct HalfEdge {
  int32_t lo, hi;
  bool forward;  // true when the face traverses it lo → hi
  bool operator<(const HalfEdge& o) const { return lo != o.lo ? lo < o.lo : hi < o.hi; }
};

struct EdgeStats {
  int open = 0, non_manifold = 0, inconsistent = 0;
};

EdgeStats edge_stats(const TriangleMesh& m) {
  std::vector<HalfEdge> edges;
  edges.reserve(static_cast<size_t>(m.num_faces()) * 3);
  for (int f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int32_t a = m.faces(f, k), b = m.faces(f, (k + 1) % 3);
      if (a == b) continue;  // a collapsed edge of a degenerate face bounds nothing
      edges.push_back({std::min(a, b), std::max(a, b), a < b});
    }
  }
  std::sort(edges.begin(), edges.end());
  EdgeStats s;
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const size_t n = j - i;
    if (n == 1) ++s.open;
    if (n > 2) ++s.non_manifold;
    if (n == 2 && edges[i].forward == edges[i + 1].forward) ++s.inconsistent;
    i = j;
  }
  return s;
}

}  // namespace

void TriangleMesh::validate() const {
  const int nv = num_vertices();
  for (int f = 0; f < num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      GEARS_CHECK(faces(f, k) >= 0 && faces(f, k) < nv, "mesh face ", f, " refers to vertex ",
                  faces(f, k), " but the mesh has ", nv, " vertices; the mesh is corrupt");
    }
  }
  GEARS_CHECK(vertices.allFinite(), "mesh has non-finite vertex coordinates");
}

Points TriangleMesh::face_normals() const {
  Points n(num_faces(), 3);
  for (int f = 0; f < num_faces(); ++f) {
    const Vec3d c = face_cross(*this, f);
    const double len = c.norm();
    n.row(f) = (len > 0 ? Vec3d(c / len) : Vec3d::Zero()).cast<float>().transpose();
  }
  return n;
}

Points TriangleMesh::vertex_normals() const {
  // The unnormalised cross product is the normal weighted by twice the area: summing it is
  // exactly the area-weighted mean up to a scale that the normalisation removes.
  PointsD acc = PointsD::Zero(num_vertices(), 3);
  for (int f = 0; f < num_faces(); ++f) {
    const Vec3d c = face_cross(*this, f);
    for (int k = 0; k < 3; ++k) acc.row(faces(f, k)) += c.transpose();
  }
  Points n(num_vertices(), 3);
  for (int v = 0; v < num_vertices(); ++v) {
    const double len = acc.row(v).norm();
    n.row(v) = (len > 0 ? PointsD(acc.row(v) / len) : PointsD::Zero(1, 3)).cast<float>();
  }
  return n;
}

Eigen::VectorXf TriangleMesh::face_areas() const {
  Eigen::VectorXf a(num_faces());
  for (int f = 0; f < num_faces(); ++f)
    a[f] = static_cast<float>(0.5 * face_cross(*this, f).norm());
  return a;
}

double TriangleMesh::total_area() const {
  double a = 0;
  for (int f = 0; f < num_faces(); ++f) a += 0.5 * face_cross(*this, f).norm();
  return a;
}

Eigen::AlignedBox3f TriangleMesh::bounding_box() const {
  Eigen::AlignedBox3f box;  // default-constructed box is empty
  for (int v = 0; v < num_vertices(); ++v) box.extend(vertices.row(v).transpose());
  return box;
}

Vec3 TriangleMesh::extent() const {
  if (num_vertices() == 0) return Vec3::Zero();
  return bounding_box().sizes();
}

int TriangleMesh::open_edge_count() const {
  return edge_stats(*this).open;
}
int TriangleMesh::non_manifold_edge_count() const {
  return edge_stats(*this).non_manifold;
}
int TriangleMesh::inconsistent_edge_count() const {
  return edge_stats(*this).inconsistent;
}

bool TriangleMesh::is_watertight() const {
  if (empty()) return false;
  const EdgeStats s = edge_stats(*this);
  return s.open == 0 && s.non_manifold == 0;
}

double TriangleMesh::volume() const {
  double v = 0;
  for (int f = 0; f < num_faces(); ++f) {
    v += vertex_d(*this, f, 0).dot(vertex_d(*this, f, 1).cross(vertex_d(*this, f, 2)));
  }
  return v / 6.0;
}

TriangleMesh TriangleMesh::transformed(const RigidTransform& T) const {
  return TriangleMesh(T.apply(vertices), faces);
}

}  // namespace gears
