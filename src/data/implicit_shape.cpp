/// @file
/// @brief Signed-distance functions of primitives and their composition.
#include "gears/data/implicit_shape.hpp"

#include <algorithm>
#include <cmath>

#include "gears/core/error.hpp"

namespace gears {

namespace {

ImplicitShape symmetric(std::function<double(const Vec3d&)> f, const Vec3d& half) {
  return {std::move(f), -half, half};
}

double length2(double x, double y) {
  return std::sqrt(x * x + y * y);
}

}  // namespace

ImplicitShape sdf_sphere(double radius) {
  return symmetric([radius](const Vec3d& p) { return p.norm() - radius; }, Vec3d::Constant(radius));
}

ImplicitShape sdf_ellipsoid(const Vec3d& r) {
  // First-order distance estimate (exact on the surface, a bound elsewhere).
  return symmetric(
      [r](const Vec3d& p) {
        const double k0 = p.cwiseQuotient(r).norm();
        const double k1 = p.cwiseQuotient(r.cwiseProduct(r)).norm();
        return k1 > 0 ? k0 * (k0 - 1.0) / k1 : -r.minCoeff();
      },
      r);
}

ImplicitShape sdf_box(const Vec3d& half, double rounding) {
  GEARS_CHECK(rounding >= 0 && rounding <= half.minCoeff(), "box rounding ", rounding,
              " must lie in [0, smallest half extent ", half.minCoeff(), "]");
  const Vec3d inner = half - Vec3d::Constant(rounding);
  return symmetric(
      [inner, rounding](const Vec3d& p) {
        const Vec3d q = p.cwiseAbs() - inner;
        return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - rounding;
      },
      half);
}

ImplicitShape sdf_cylinder(double radius, double half_height, double rounding) {
  const double ri = radius - rounding, hi = half_height - rounding;
  GEARS_CHECK(ri >= 0 && hi >= 0, "cylinder rounding ", rounding,
              " exceeds its radius or half height");
  return symmetric(
      [ri, hi, rounding](const Vec3d& p) {
        const double dx = length2(p.x(), p.y()) - ri, dz = std::abs(p.z()) - hi;
        return std::min(std::max(dx, dz), 0.0) + length2(std::max(dx, 0.0), std::max(dz, 0.0)) -
               rounding;
      },
      Vec3d(radius, radius, half_height));
}

ImplicitShape sdf_capsule(double radius, double half_length) {
  return symmetric(
      [radius, half_length](const Vec3d& p) {
        const double z = std::clamp(p.z(), -half_length, half_length);
        return (p - Vec3d(0, 0, z)).norm() - radius;
      },
      Vec3d(radius, radius, half_length + radius));
}

ImplicitShape sdf_torus(double major, double minor) {
  return symmetric(
      [major, minor](const Vec3d& p) {
        return length2(length2(p.x(), p.y()) - major, p.z()) - minor;
      },
      Vec3d(major + minor, major + minor, minor));
}

ImplicitShape sdf_cone(double r_bottom, double r_top, double half_height) {
  // Distance to the trapezoid profile in the (r, z) half plane.
  return sdf_revolved({{-half_height, r_bottom}, {half_height, r_top}});
}

ImplicitShape sdf_superquadric(const Vec3d& r, double e1, double e2) {
  // Inside–outside function F; F^(e1/2) − 1 scaled by the smallest radius approximates distance.
  return symmetric(
      [r, e1, e2](const Vec3d& p) {
        const Vec3d q = p.cwiseQuotient(r).cwiseAbs();
        const double xy = std::pow(std::pow(q.x(), 2.0 / e2) + std::pow(q.y(), 2.0 / e2), e2 / e1);
        const double F = xy + std::pow(q.z(), 2.0 / e1);
        return (std::pow(F, e1 / 2.0) - 1.0) * r.minCoeff();
      },
      r);
}

ImplicitShape sdf_revolved(const std::vector<Eigen::Vector2d>& profile_in) {
  GEARS_CHECK(profile_in.size() >= 2, "a revolved profile needs at least two (z, r) points");
  // Closed polygon in the (r, z) half plane: down the axis, along the profile, back.
  std::vector<Eigen::Vector2d> poly;  // (r, z)
  poly.emplace_back(0.0, profile_in.front().x());
  double rmax = 0;
  for (const auto& zr : profile_in) {
    GEARS_CHECK(zr.y() >= 0, "a revolved profile radius must be non-negative");
    poly.emplace_back(zr.y(), zr.x());
    rmax = std::max(rmax, zr.y());
  }
  poly.emplace_back(0.0, profile_in.back().x());
  const double zmin = profile_in.front().x(), zmax = profile_in.back().x();
  auto f = [poly](const Vec3d& p) {
    const Eigen::Vector2d q(length2(p.x(), p.y()), p.z());
    double d2 = std::numeric_limits<double>::max();
    bool inside = false;
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Eigen::Vector2d e = poly[i] - poly[j], w = q - poly[j];
      const double t = std::clamp(w.dot(e) / std::max(e.squaredNorm(), 1e-30), 0.0, 1.0);
      // The closing edge runs along the axis of revolution: not a surface, parity only.
      if (i != 0) d2 = std::min(d2, (w - e * t).squaredNorm());
      // Even–odd crossing rule along +r.
      if ((poly[i].y() > q.y()) != (poly[j].y() > q.y()) &&
          q.x() <
              (poly[j].x() - poly[i].x()) * (q.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) +
                  poly[i].x()) {
        inside = !inside;
      }
    }
    return inside ? -std::sqrt(d2) : std::sqrt(d2);
  };
  return {f, Vec3d(-rmax, -rmax, zmin), Vec3d(rmax, rmax, zmax)};
}

ImplicitShape sdf_union(const ImplicitShape& a, const ImplicitShape& b, double k) {
  auto fa = a.sdf, fb = b.sdf;
  ImplicitShape out;
  out.sdf = [fa, fb, k](const Vec3d& p) {
    const double da = fa(p), db = fb(p);
    if (k <= 0) return std::min(da, db);
    const double h = std::clamp(0.5 + 0.5 * (db - da) / k, 0.0, 1.0);
    return db * (1 - h) + da * h - k * h * (1 - h);  // polynomial smooth minimum
  };
  const Vec3d pad = Vec3d::Constant(std::max(k, 0.0));
  out.box_min = a.box_min.cwiseMin(b.box_min) - pad;
  out.box_max = a.box_max.cwiseMax(b.box_max) + pad;
  return out;
}

ImplicitShape sdf_subtract(const ImplicitShape& a, const ImplicitShape& b) {
  auto fa = a.sdf, fb = b.sdf;
  return {[fa, fb](const Vec3d& p) { return std::max(fa(p), -fb(p)); }, a.box_min, a.box_max};
}

ImplicitShape sdf_transform(const ImplicitShape& s, const Mat3d& R, const Vec3d& t) {
  auto f = s.sdf;
  const Mat3d Rt = R.transpose();
  ImplicitShape out;
  out.sdf = [f, Rt, t](const Vec3d& p) { return f(Rt * (p - t)); };
  // Box of the transformed corners.
  out.box_min = Vec3d::Constant(std::numeric_limits<double>::max());
  out.box_max = -out.box_min;
  for (int c = 0; c < 8; ++c) {
    const Vec3d corner((c & 1) ? s.box_max.x() : s.box_min.x(),
                       (c & 2) ? s.box_max.y() : s.box_min.y(),
                       (c & 4) ? s.box_max.z() : s.box_min.z());
    const Vec3d q = R * corner + t;
    out.box_min = out.box_min.cwiseMin(q);
    out.box_max = out.box_max.cwiseMax(q);
  }
  return out;
}

}  // namespace gears
