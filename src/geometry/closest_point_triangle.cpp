/// @file
/// @brief Closest point on a triangle by Voronoi-region classification.
#include "gears/geometry/closest_point_triangle.hpp"

#include <algorithm>

namespace gears {
namespace {

/// Closest point on segment [a, b]: the parameter s in [0, 1] of a + s (b − a).
double segment_param(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double len2 = ab.squaredNorm();
  return len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
}

TrianglePoint degenerate_closest(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const double s_ab = segment_param(p, a, b), s_bc = segment_param(p, b, c),
               s_ca = segment_param(p, c, a);
  const TrianglePoint cand[3] = {{a + s_ab * (b - a), {1 - s_ab, s_ab, 0}},
                                 {b + s_bc * (c - b), {0, 1 - s_bc, s_bc}},
                                 {c + s_ca * (a - c), {s_ca, 0, 1 - s_ca}}};
  int best = 0;
  for (int i = 1; i < 3; ++i) {
    if ((cand[i].point - p).squaredNorm() < (cand[best].point - p).squaredNorm()) best = i;
  }
  return cand[best];
}

}  // namespace

TrianglePoint closest_point_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b,
                                        const Vec3d& c) {
  const Vec3d ab = b - a, ac = c - a, ap = p - a;
  // Near-collinear corners make the region tests below ill-conditioned: use the edges.
  if (ab.cross(ac).squaredNorm() <= 1e-20 * ab.squaredNorm() * ac.squaredNorm()) {
    return degenerate_closest(p, a, b, c);
  }
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, {1, 0, 0}};  // corner a

  const Vec3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, {0, 1, 0}};  // corner b

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) {  // edge ab
    const double v = d1 / (d1 - d3);
    return {a + v * ab, {1 - v, v, 0}};
  }

  const Vec3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, {0, 0, 1}};  // corner c

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) {  // edge ac
    const double w = d2 / (d2 - d6);
    return {a + w * ac, {1 - w, 0, w}};
  }

  const double va = d3 * d6 - d5 * d4;
  const double e1 = d4 - d3, e2 = d5 - d6;
  if (va <= 0 && e1 >= 0 && e2 >= 0 && e1 + e2 > 0) {  // edge bc
    const double w = e1 / (e1 + e2);
    return {b + w * (c - b), {0, 1 - w, w}};
  }

  const double sum = va + vb + vc;  // proportional to the squared doubled area
  if (!(sum > 0)) return degenerate_closest(p, a, b, c);
  const double v = vb / sum, w = vc / sum;
  return {a + v * ab + w * ac, {1 - v - w, v, w}};
}

}  // namespace gears
