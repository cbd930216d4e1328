/// @file
/// @brief SdfGrid construction (closest points + scanline signs) and trilinear evaluation.
#include "gears/geometry/sdf_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gears/core/error.hpp"
#include "gears/geometry/voxelize.hpp"
#include "parallel.hpp"

namespace gears {

SdfGrid SdfGrid::build(const TriangleMesh& mesh, float pitch, float padding, float band) {
  return build(MeshQuery(mesh), pitch, padding, band);
}

SdfGrid SdfGrid::build(const MeshQuery& query, float pitch, float padding, float band) {
  const TriangleMesh& mesh = query.mesh();
  GEARS_CHECK(mesh.num_faces() > 0, "SdfGrid::build: the mesh has no faces");
  GEARS_CHECK(pitch > 0 && std::isfinite(pitch), "SdfGrid::build: pitch must be positive, got ",
              pitch);
  GEARS_CHECK(padding >= 0 && std::isfinite(padding),
              "SdfGrid::build: padding must be non-negative, got ", padding);
  GEARS_CHECK(band > 0, "SdfGrid::build: band must be positive, got ", band);
  const Eigen::AlignedBox3f bb = mesh.bounding_box();
  SdfGrid g;
  g.m_pitch = pitch;
  g.m_origin = bb.min() - Vec3::Constant(padding);
  const Eigen::Array3d cells =
      ((bb.sizes().cast<double>().array() + 2.0 * padding) / pitch).ceil().max(1.0);
  GEARS_CHECK((cells + 1).prod() <= 268435456.0, "SdfGrid::build: pitch ", pitch, " m over ",
              bb.sizes().transpose(), " m needs ", (cells + 1).prod(),
              " nodes; use a larger pitch");
  g.m_dims = (cells + 1).cast<int>().matrix();
  g.m_max = g.m_origin + pitch * (g.m_dims.array() - 1).cast<float>().matrix();

  const std::vector<uint8_t> inside =
      solid_occupancy(query, g.m_origin.cast<double>(), pitch, g.m_dims);
  const long nx = g.m_dims.x(), ny = g.m_dims.y();
  const long n = static_cast<long>(inside.size());
  g.m_values.resize(inside.size());
  detail::parallel_for(n, 1024, [&](long b, long e) {
    // Bounds of node idx's distance from the last node of its row that was searched, d nodes
    // back: d ± n·pitch (triangle inequality). The upper one as the search radius makes the
    // build ~1.5× faster (BM_SdfGridBuild 103 → 70 ms); the lower one lets a band skip the
    // nodes that cannot be within it.
    float upper = std::numeric_limits<float>::infinity(), lower = 0;
    for (long idx = b; idx < e; ++idx) {
      const long i = idx % nx, j = (idx / nx) % ny, k = idx / (nx * ny);
      if (i == 0) upper = std::numeric_limits<float>::infinity(), lower = 0;
      const bool in = inside[static_cast<size_t>(idx)] != 0;
      if (!in && lower >= band) {  // beyond the band: no search
        g.m_values[static_cast<size_t>(idx)] = band;
      } else {
        const Vec3 p = g.m_origin + pitch * Vec3(static_cast<float>(i), static_cast<float>(j),
                                                 static_cast<float>(k));
        const float d = query.closest_point(p, upper).distance;
        upper = lower = d;
        g.m_values[static_cast<size_t>(idx)] = in ? -d : std::min(d, band);
      }
      upper += pitch;
      lower -= pitch;
    }
  });
  return g;
}

SdfGrid SdfGrid::mirrored_x() const {
  SdfGrid g = *this;
  g.m_origin.x() = -m_max.x();
  g.m_max.x() = -m_origin.x();
  const size_t nx = static_cast<size_t>(m_dims.x());
  for (size_t row = 0; row < m_values.size(); row += nx)
    std::reverse(g.m_values.begin() + static_cast<long>(row),
                 g.m_values.begin() + static_cast<long>(row + nx));
  return g;
}

float SdfGrid::interpolate(const Vec3& p, Vec3* grad) const {
  // Cell index and local coordinates in [0, 1]; the last cell takes points on the far face.
  Eigen::Vector3i c;
  Vec3 f;
  for (int a = 0; a < 3; ++a) {
    const float u = (p[a] - m_origin[a]) / m_pitch;
    c[a] = std::clamp(static_cast<int>(std::floor(u)), 0, m_dims[a] - 2);
    f[a] = std::clamp(u - static_cast<float>(c[a]), 0.0f, 1.0f);
  }
  float v[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) v[dx][dy][dz] = node(c.x() + dx, c.y() + dy, c.z() + dz);
  const float x = f.x(), y = f.y(), z = f.z();
  // Interpolate along x, then y, then z; the gradient is the derivative of the same product.
  const float v00 = v[0][0][0] + x * (v[1][0][0] - v[0][0][0]);
  const float v10 = v[0][1][0] + x * (v[1][1][0] - v[0][1][0]);
  const float v01 = v[0][0][1] + x * (v[1][0][1] - v[0][0][1]);
  const float v11 = v[0][1][1] + x * (v[1][1][1] - v[0][1][1]);
  const float v0 = v00 + y * (v10 - v00), v1 = v01 + y * (v11 - v01);
  if (grad) {
    const float dx00 = v[1][0][0] - v[0][0][0], dx10 = v[1][1][0] - v[0][1][0];
    const float dx01 = v[1][0][1] - v[0][0][1], dx11 = v[1][1][1] - v[0][1][1];
    const float dx0 = dx00 + y * (dx10 - dx00), dx1 = dx01 + y * (dx11 - dx01);
    *grad = Vec3(dx0 + z * (dx1 - dx0), (v10 - v00) + z * ((v11 - v01) - (v10 - v00)), v1 - v0) /
            m_pitch;
  }
  return v0 + z * (v1 - v0);
}

float SdfGrid::lower_bound(const Vec3& p) const {
  GEARS_CHECK(!m_values.empty(), "SdfGrid: queried before build()");
  const Vec3 c = p.cwiseMax(m_origin).cwiseMin(m_max);
  const float d = (p - c).norm();
  if (d == 0) return interpolate(p, nullptr);
  return std::max(d, interpolate(c, nullptr) - d);
}

float SdfGrid::evaluate(const Vec3& p, Vec3* grad) const {
  GEARS_CHECK(!m_values.empty(), "SdfGrid: queried before build()");
  const Vec3 c = p.cwiseMax(m_origin).cwiseMin(m_max);
  const Vec3 out = p - c;
  const float d = out.norm();
  if (d == 0) return interpolate(p, grad);
  const float v = interpolate(c, grad);
  if (grad) {
    // d/dp of value(clamp(p)) + |p − clamp(p)|: clamped axes take the distance term only.
    for (int a = 0; a < 3; ++a) {
      (*grad)[a] = out[a] != 0 ? out[a] / d : (*grad)[a];
    }
  }
  return v + d;
}

float SdfGrid::value(const Vec3& p) const {
  return evaluate(p, nullptr);
}

Vec3 SdfGrid::gradient(const Vec3& p) const {
  Vec3 g;
  evaluate(p, &g);
  return g;
}

Eigen::VectorXf SdfGrid::value_batch(const Points& points) const {
  Eigen::VectorXf v(points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i) v[i] = value(Vec3(points.row(i).transpose()));
  return v;
}

Points SdfGrid::gradient_batch(const Points& points) const {
  Points g(points.rows(), 3);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    g.row(i) = gradient(Vec3(points.row(i).transpose())).transpose();
  }
  return g;
}

}  // namespace gears
