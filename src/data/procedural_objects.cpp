/// @file
/// @brief Procedural household-like objects as implicit shapes.
#include "gears/data/procedural_objects.hpp"

#include <cmath>
#include <random>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"

namespace gears {

namespace {

const char* const kKindNames[] = {"box",       "sphere", "cylinder", "capsule",
                                  "ellipsoid", "torus",  "cone",     "superquadric",
                                  "mug",       "bottle", "hammer",   "pan"};

/// Uniform numbers in [lo, hi) from a 64-bit engine, identical on every platform
/// (std::uniform_real_distribution is implementation-defined).
class Draw {
 public:
  explicit Draw(uint64_t seed) : m_rng(seed) {}
  double operator()(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(m_rng() >> 11) * (1.0 / 9007199254740992.0);
  }

 private:
  std::mt19937_64 m_rng;
};

/// Scales a shape uniformly so that its largest box extent is `size`, and sets it on z = 0.
ImplicitShape fit_to_size(const ImplicitShape& s, double size) {
  const Vec3d extent = s.box_max - s.box_min;
  const double scale = size / extent.maxCoeff();
  const Vec3d centre = 0.5 * (s.box_min + s.box_max);
  const Vec3d shift(-centre.x() * scale, -centre.y() * scale, -s.box_min.z() * scale);
  auto f = s.sdf;
  ImplicitShape out;
  out.sdf = [f, scale, shift](const Vec3d& p) { return f((p - shift) / scale) * scale; };
  out.box_min = s.box_min * scale + shift;
  out.box_max = s.box_max * scale + shift;
  return out;
}

ImplicitShape mug(Draw& d) {
  const double r = d(0.035, 0.05), h = d(0.08, 0.12), wall = d(0.004, 0.007);
  const ImplicitShape body = sdf_cylinder(r, 0.5 * h, 0.003);
  const ImplicitShape cavity = sdf_transform(sdf_cylinder(r - wall, 0.5 * h, 0.002),
                                             Mat3d::Identity(), Vec3d(0, 0, wall + 0.002));
  const double handle_major = d(0.022, 0.032), handle_minor = d(0.005, 0.008);
  // Handle: a torus standing in the xz plane, half buried in the wall.
  const ImplicitShape handle = sdf_transform(sdf_torus(handle_major, handle_minor),
                                             axis_angle_to_matrix(Vec3d(M_PI / 2, 0, 0)),
                                             Vec3d(r + 0.3 * handle_major, 0, 0.05 * h));
  const ImplicitShape outer =
      sdf_union(body, sdf_subtract(handle, sdf_cylinder(r - wall, 0.5 * h)), 0.003);
  return sdf_subtract(outer, cavity);
}

ImplicitShape bottle(Draw& d) {
  const double r = d(0.03, 0.045), body = d(0.1, 0.16), neck_r = d(0.011, 0.016),
               neck = d(0.03, 0.05), shoulder = d(0.025, 0.05);
  return sdf_revolved({{0.0, r * 0.96},
                       {0.004, r},
                       {body, r},
                       {body + 0.5 * shoulder, 0.5 * (r + neck_r) + 0.2 * (r - neck_r)},
                       {body + shoulder, neck_r},
                       {body + shoulder + neck, neck_r},
                       {body + shoulder + neck + 0.004, neck_r * 1.15},
                       {body + shoulder + neck + 0.018, neck_r * 1.15}});
}

ImplicitShape hammer(Draw& d) {
  const double handle_r = d(0.012, 0.018), handle_len = d(0.22, 0.3);
  const Vec3d head_half(d(0.05, 0.07), d(0.014, 0.02), d(0.014, 0.02));
  const ImplicitShape handle = sdf_capsule(handle_r, 0.5 * handle_len);
  const ImplicitShape head = sdf_transform(sdf_box(head_half, 0.004), Mat3d::Identity(),
                                           Vec3d(0.2 * head_half.x(), 0, 0.5 * handle_len));
  return sdf_union(handle, head, 0.004);
}

ImplicitShape pan(Draw& d) {
  const double r = d(0.08, 0.12), depth = d(0.025, 0.045), wall = d(0.004, 0.006);
  const ImplicitShape dish = sdf_subtract(sdf_cylinder(r, 0.5 * depth, 0.004),
                                          sdf_transform(sdf_cylinder(r - wall, 0.5 * depth, 0.004),
                                                        Mat3d::Identity(), Vec3d(0, 0, wall)));
  const double handle_len = d(0.12, 0.18), handle_r = d(0.009, 0.013);
  const ImplicitShape handle = sdf_transform(sdf_capsule(handle_r, 0.5 * handle_len),
                                             axis_angle_to_matrix(Vec3d(0, M_PI / 2, 0)),
                                             Vec3d(r + 0.5 * handle_len - 0.005, 0, 0.15 * depth));
  return sdf_union(dish, handle, 0.004);
}

}  // namespace

const std::vector<ObjectKind>& all_object_kinds() {
  static const std::vector<ObjectKind> kinds = [] {
    std::vector<ObjectKind> k;
    for (int i = 0; i <= static_cast<int>(ObjectKind::kPan); ++i)
      k.push_back(static_cast<ObjectKind>(i));
    return k;
  }();
  return kinds;
}

std::string object_kind_name(ObjectKind kind) {
  return kKindNames[static_cast<int>(kind)];
}

ObjectKind parse_object_kind(const std::string& name) {
  std::string valid;
  for (ObjectKind k : all_object_kinds()) {
    if (object_kind_name(k) == name) return k;
    valid += (valid.empty() ? "" : ", ") + object_kind_name(k);
  }
  GEARS_FAIL("unknown object kind '", name, "'; valid kinds: ", valid);
}

ImplicitShape make_object_shape(ObjectKind kind, double size, uint64_t seed) {
  GEARS_CHECK(size > 0.005 && size < 1.0, "object size ", size, " m is outside (0.005, 1) m");
  Draw d(seed);
  ImplicitShape s;
  switch (kind) {
    case ObjectKind::kBox:
      s = sdf_box(Vec3d(d(0.3, 1), d(0.3, 1), d(0.3, 1)), 0.05);
      break;
    case ObjectKind::kSphere:
      s = sdf_sphere(1.0);
      break;
    case ObjectKind::kCylinder:
      s = sdf_cylinder(d(0.2, 0.6), d(0.4, 1.0), 0.03);
      break;
    case ObjectKind::kCapsule:
      s = sdf_capsule(d(0.15, 0.4), d(0.3, 0.8));
      break;
    case ObjectKind::kEllipsoid:
      s = sdf_ellipsoid(Vec3d(d(0.4, 1), d(0.4, 1), d(0.4, 1)));
      break;
    case ObjectKind::kTorus:
      s = sdf_torus(1.0, d(0.2, 0.45));
      break;
    case ObjectKind::kCone:
      s = sdf_cone(d(0.4, 0.8), d(0.05, 0.3), d(0.4, 0.8));
      break;
    case ObjectKind::kSuperquadric:
      s = sdf_superquadric(Vec3d(d(0.5, 1), d(0.5, 1), d(0.5, 1)), d(0.3, 1.5), d(0.3, 1.5));
      break;
    case ObjectKind::kMug:
      s = mug(d);
      break;
    case ObjectKind::kBottle:
      s = bottle(d);
      break;
    case ObjectKind::kHammer:
      s = hammer(d);
      break;
    case ObjectKind::kPan:
      s = pan(d);
      break;
  }
  return fit_to_size(s, size);
}

}  // namespace gears
