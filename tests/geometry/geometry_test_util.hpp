/// @file
/// @brief What geometry-producing tests share: random points, the topology of a triangle mesh
/// (closed, consistently oriented, manifold, its Euler characteristic and components) and the
/// signed volume.
#pragma once

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "gears/core/types.hpp"

namespace gears::test {

/// n points uniform in the cube [−scale, scale]³.
inline Points random_points(int n, std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> u(-scale, scale);
  Points p(n, 3);
  for (int i = 0; i < n; ++i) p.row(i) << u(rng), u(rng), u(rng);
  return p;
}

struct Topology {
  int bad_edges = 0;        ///< edges not in exactly two faces
  int same_direction = 0;   ///< edges both faces walk the same way (orientation flips)
  int bad_vertices = 0;     ///< used vertices whose faces do not form one fan (pinched)
  int unused_vertices = 0;  ///< vertices in no face
  int euler = 0;            ///< V − E + F over all vertices
  int components = 0;       ///< connected components of the used vertices
};

inline Topology topology(int num_verts, const Faces& F) {
  Topology t;
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) ++directed[{F(f, c), F(f, (c + 1) % 3)}];
  std::map<std::pair<int, int>, int> undirected;
  for (const auto& [e, n] : directed) {
    t.same_direction += n - 1;
    undirected[{std::min(e.first, e.second), std::max(e.first, e.second)}] += n;
  }
  for (const auto& [e, n] : undirected) t.bad_edges += n != 2;
  t.euler = num_verts - static_cast<int>(undirected.size()) + static_cast<int>(F.rows());
  // Vertex link: the opposite edges of a vertex's faces must chain into a single cycle.
  std::vector<std::map<int, int>> link(static_cast<size_t>(num_verts));
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) link[F(f, c)][F(f, (c + 1) % 3)] = F(f, (c + 2) % 3);
  std::vector<int> parent(static_cast<size_t>(num_verts));
  for (int v = 0; v < num_verts; ++v) parent[v] = v;
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::set<int> used;
  for (int v = 0; v < num_verts; ++v) {
    if (link[v].empty()) {
      ++t.unused_vertices;
      continue;
    }
    used.insert(v);
    int a = link[v].begin()->first, steps = 0;
    const int start = a;
    do {
      auto it = link[v].find(a);
      if (it == link[v].end()) break;
      a = it->second;
    } while (++steps <= static_cast<int>(link[v].size()) && a != start);
    t.bad_vertices += a != start || steps != static_cast<int>(link[v].size());
    for (const auto& [u, w] : link[v]) parent[find(u)] = find(v);
  }
  std::set<int> roots;
  for (int v : used) roots.insert(find(v));
  t.components = static_cast<int>(roots.size());
  return t;
}

/// Signed volume Σ_f v0·(v1×v2)/6: positive for a closed mesh with outward normals.
inline double signed_volume(const Points& V, const Faces& F) {
  double vol = 0;
  for (int f = 0; f < F.rows(); ++f)
    vol += V.row(F(f, 0)).cast<double>().dot(
               V.row(F(f, 1)).cast<double>().cross(V.row(F(f, 2)).cast<double>())) /
           6.0;
  return vol;
}

}  // namespace gears::test
