/// @file
/// @brief Marching cubes with per-face contour pairing (asymptotic decider) and edge welding.
#include "gears/geometry/marching_cubes.hpp"

#include <array>
#include <cstdint>

#include "gears/core/error.hpp"

namespace gears {

namespace {

// Cube corner c has offset (c & 1, (c >> 1) & 1, (c >> 2) & 1).
Eigen::Vector3i corner_offset(int c) {
  return {c & 1, (c >> 1) & 1, (c >> 2) & 1};
}

// The 12 cube edges as (lower corner, axis); the upper corner is lower | (1 << axis).
struct CubeEdge {
  int corner;
  int axis;
};

// One cube face: its 4 corners counter-clockwise seen from outside the cube, and the cube
// edge between corner[i] and corner[(i + 1) % 4].
struct CubeFace {
  std::array<int, 4> corners;
  std::array<int, 4> edges;
};

struct CubeTables {
  std::array<CubeEdge, 12> edges{};
  std::array<CubeFace, 6> faces{};

  CubeTables() {
    int n = 0;
    for (int axis = 0; axis < 3; ++axis)
      for (int c = 0; c < 8; ++c)
        if (!(c & (1 << axis))) edges[n++] = {c, axis};
    auto edge_of = [&](int a, int b) {
      const int lo = a < b ? a : b;
      const int axis = (a ^ b) == 1 ? 0 : ((a ^ b) == 2 ? 1 : 2);
      for (int e = 0; e < 12; ++e)
        if (edges[e].corner == lo && edges[e].axis == axis) return e;
      return -1;
    };
    int f = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        // (0,0),(1,0),(1,1),(0,1) in (u,v) turns about e_u × e_v = e_axis: counter-clockwise
        // seen from outside on the +axis face; the −axis face takes the reverse order.
        std::array<int, 4> q = {0, 1 << u, (1 << u) | (1 << v), 1 << v};
        for (int& c : q) c |= side << axis;
        if (side == 0) std::swap(q[1], q[3]);
        faces[f].corners = q;
        for (int i = 0; i < 4; ++i) faces[f].edges[i] = edge_of(q[i], q[(i + 1) % 4]);
        ++f;
      }
    }
  }
};

const CubeTables& tables() {
  static const CubeTables t;
  return t;
}

}  // namespace

void marching_cubes(const ScalarGrid& grid, Points& vertices, Faces& faces, float iso) {
  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  GEARS_CHECK(
      nx >= 0 && ny >= 0 && nz >= 0 && grid.values.size() == static_cast<size_t>(nx) * ny * nz,
      "marching_cubes: the grid has ", grid.values.size(), " values for dims ", nx, "×", ny, "×",
      nz, "; give nx·ny·nz samples, x fastest");
  GEARS_CHECK(grid.spacing > 0.0f, "marching_cubes: spacing must be positive, got ", grid.spacing);
  const CubeTables& T = tables();
  std::vector<Vec3> out_v;
  std::vector<Eigen::Matrix<int32_t, 1, 3>> out_f;
  // Vertex of each grid edge (3 per sample: +x, +y, +z), created on first use.
  std::vector<int32_t> edge_vertex(static_cast<size_t>(nx) * ny * nz * 3, -1);

  auto sample = [&](int i, int j, int k) { return grid.at(i, j, k) - iso; };
  auto vertex_on = [&](int i, int j, int k, int axis) {
    const size_t id =
        (static_cast<size_t>(i) + static_cast<size_t>(nx) * (j + static_cast<size_t>(ny) * k)) * 3 +
        axis;
    if (edge_vertex[id] >= 0) return edge_vertex[id];
    Eigen::Vector3i p1(i, j, k);
    p1[axis] += 1;
    const float f0 = sample(i, j, k), f1 = sample(p1.x(), p1.y(), p1.z());
    // Keep vertices strictly inside the edge so no two coincide at a grid point.
    float t = f0 / (f0 - f1);
    t = t < 1e-3f ? 1e-3f : (t > 1.0f - 1e-3f ? 1.0f - 1e-3f : t);
    Vec3 p = grid.origin + grid.spacing * Vec3(static_cast<float>(i), static_cast<float>(j),
                                               static_cast<float>(k));
    p[axis] += grid.spacing * t;
    edge_vertex[id] = static_cast<int32_t>(out_v.size());
    out_v.push_back(p);
    return edge_vertex[id];
  };

  for (int k = 0; k + 1 < nz; ++k) {
    for (int j = 0; j + 1 < ny; ++j) {
      for (int i = 0; i + 1 < nx; ++i) {
        std::array<float, 8> f;
        int inside_mask = 0;
        for (int c = 0; c < 8; ++c) {
          f[c] = sample(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          if (f[c] < 0.0f) inside_mask |= 1 << c;
        }
        if (inside_mask == 0 || inside_mask == 255) continue;
        // next[e]: the cube edge that follows edge e on the contour. Each face pairs an
        // "in" crossing (outside → inside along its counter-clockwise walk) with an "out"
        // crossing; every crossing edge is walked once in each direction by its two faces,
        // so each crossing has exactly one successor and the contours are disjoint cycles.
        std::array<int, 12> next;
        next.fill(-1);
        std::array<int, 6> ambiguous_faces{};  // faces with four crossings
        int n_ambiguous = 0;
        for (int fi = 0; fi < 6; ++fi) {
          const CubeFace& face = T.faces[fi];
          std::array<int, 4> order{};  // crossing edges in walk order, +1 in / −1 out
          std::array<int, 4> kind{};
          int n = 0;
          for (int s = 0; s < 4; ++s) {
            const bool a_in = f[face.corners[s]] < 0.0f;
            const bool b_in = f[face.corners[(s + 1) % 4]] < 0.0f;
            if (a_in == b_in) continue;
            order[n] = face.edges[s];
            kind[n] = b_in ? 1 : -1;
            ++n;
          }
          if (n == 0) continue;
          bool connect_inside = false;
          if (n == 4) {
            ambiguous_faces[n_ambiguous++] = fi;
            // Asymptotic decider: the bilinear interpolant's saddle value on this face.
            const float a = f[face.corners[0]], b = f[face.corners[1]], c = f[face.corners[2]],
                        d = f[face.corners[3]];
            const float den = a + c - b - d;
            const float saddle = den != 0.0f ? (a * c - b * d) / den : 0.0f;
            connect_inside = saddle < 0.0f;
          }
          for (int m = 0; m < n; ++m) {
            if (kind[m] != 1) continue;
            // Inside corners separated: the in crossing closes on the next out crossing
            // (cutting off the inside run between them); connected: on the previous one.
            const int partner = connect_inside ? (m + n - 1) % n : (m + 1) % n;
            next[order[m]] = order[partner];
          }
        }
        std::array<bool, 12> used{};
        for (int e0 = 0; e0 < 12; ++e0) {
          if (next[e0] < 0 || used[e0]) continue;
          std::array<int32_t, 12> loop{};
          std::array<bool, 12> in_loop{};
          int len = 0;
          for (int e = e0; !used[e]; e = next[e]) {
            used[e] = true;
            in_loop[e] = true;
            const CubeEdge& ce = T.edges[e];
            const Eigen::Vector3i o = corner_offset(ce.corner);
            loop[len++] = vertex_on(i + o.x(), j + o.y(), k + o.z(), ce.axis);
          }
          // A loop that crosses an ambiguous face twice has two non-adjacent vertices on that
          // face; a fan diagonal between them could also be made by the neighbouring cube,
          // giving an edge with four faces. Such loops get a private centre vertex instead.
          bool centre = false;
          for (int a = 0; a < n_ambiguous && !centre; ++a) {
            int on_face = 0;
            for (int e : T.faces[ambiguous_faces[a]].edges) on_face += in_loop[e] ? 1 : 0;
            centre = on_face == 4;
          }
          if (centre) {
            Vec3 c = Vec3::Zero();
            for (int t = 0; t < len; ++t) c += out_v[loop[t]];
            const auto mid = static_cast<int32_t>(out_v.size());
            out_v.push_back(c / static_cast<float>(len));
            for (int t = 0; t < len; ++t) out_f.push_back({mid, loop[t], loop[(t + 1) % len]});
          } else {
            for (int t = 1; t + 1 < len; ++t) out_f.push_back({loop[0], loop[t], loop[t + 1]});
          }
        }
      }
    }
  }
  vertices.resize(static_cast<Eigen::Index>(out_v.size()), 3);
  for (size_t v = 0; v < out_v.size(); ++v) vertices.row(static_cast<Eigen::Index>(v)) = out_v[v];
  faces.resize(static_cast<Eigen::Index>(out_f.size()), 3);
  for (size_t t = 0; t < out_f.size(); ++t) faces.row(static_cast<Eigen::Index>(t)) = out_f[t];
}

}  // namespace gears
