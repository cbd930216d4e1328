/// @file
/// @brief SdfGrid: sign, value against the exact sphere distance, unit gradient, outside values.
#include "gears/geometry/sdf_grid.hpp"

#include <gtest/gtest.h>

#include <random>

#include "gears/core/error.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/primitives.hpp"

using namespace gears;

namespace {
Points random_points(int n, std::mt19937& rng, const Vec3& lo, const Vec3& hi) {
  std::uniform_real_distribution<float> u(0, 1);
  Points p(n, 3);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) p(i, a) = lo[a] + u(rng) * (hi[a] - lo[a]);
  }
  return p;
}
/// A 6 × 4 × 2 cm box turned off the grid's axes.
TriangleMesh tilted_box() {
  return box(Vec3(0.06f, 0.04f, 0.02f))
      .transformed(RigidTransform::from_axis_angle(Vec3d(0.3, 0.2, 0.1), Vec3d::Zero()));
}
}  // namespace

TEST(SdfGrid, SphereValueSignAndGradient) {
  const float r = 0.05f, pitch = 0.004f;
  const SdfGrid g = SdfGrid::build(icosphere(r, 4), pitch, 0.01f);
  EXPECT_EQ(g.dims(), Eigen::Vector3i::Constant(31));  // 0.12 m / 4 mm + 1
  std::mt19937 rng(1);
  const Points pts = random_points(3000, rng, Vec3::Constant(-0.06f), Vec3::Constant(0.06f));
  int checked = 0;
  double norm_err_sum = 0;
  for (int i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const float exact = p.norm() - r;
    const float v = g.value(p);
    // Trilinear error of |p| − r is O(pitch²/|p|), large only at the kink at the centre; the
    // polyhedron is within 0.1 mm of r.
    EXPECT_NEAR(v, exact, (p.norm() > 0.3f * r ? 0.1f : 0.5f) * pitch) << p.transpose();
    if (std::abs(exact) > pitch) {
      EXPECT_EQ(v < 0, exact < 0) << p.transpose();
    }
    if (p.norm() > 0.4f * r) {  // away from the medial axis (the centre)
      ++checked;
      const Vec3 grad = g.gradient(p);
      // The interpolant's gradient errs by O(pitch/|p|) (the field's curvature), at most 0.1
      // here and far less on average.
      norm_err_sum += std::abs(grad.norm() - 1.0f);
      EXPECT_NEAR(grad.norm(), 1.0f, 0.1f) << p.transpose();
      EXPECT_GT(grad.normalized().dot(p.normalized()), 0.95f) << p.transpose();
    }
  }
  EXPECT_GT(checked, 2500);
  EXPECT_LT(norm_err_sum / checked, 0.02);
}

TEST(SdfGrid, GradientIsTheDerivativeOfValue) {
  const SdfGrid g = SdfGrid::build(box(Vec3(0.08f, 0.05f, 0.03f)), 0.005f, 0.01f);
  std::mt19937 rng(2);
  // Inside and well outside the grid box, where the extension applies.
  const Points pts = random_points(500, rng, Vec3::Constant(-0.12f), Vec3::Constant(0.12f));
  const float h = 1e-4f;
  for (int i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const Vec3 grad = g.gradient(p);
    for (int a = 0; a < 3; ++a) {
      Vec3 e = Vec3::Zero();
      e[a] = h;
      const float fd = (g.value(p + e) - g.value(p - e)) / (2 * h);
      // Central differences straddle a cell face now and then (the gradient jumps there).
      if (std::abs(fd - grad[a]) > 2e-2f) {
        const float u = (p[a] - g.origin()[a]) / g.pitch();
        EXPECT_LT(std::abs(u - std::round(u)), 2 * h / g.pitch()) << p.transpose() << " axis " << a;
      }
    }
  }
}

TEST(SdfGrid, BoxSignsAndUnitGradientAwayFromMedialAxis) {
  const Vec3 half(0.04f, 0.03f, 0.02f);
  const float pitch = 0.002f;
  const SdfGrid g = SdfGrid::build(box(2 * half), pitch, 0.01f);
  std::mt19937 rng(3);
  const Points pts =
      random_points(3000, rng, -half - Vec3::Constant(0.01f), half + Vec3::Constant(0.01f));
  int linear = 0, curved = 0;
  double curved_err_sum = 0;
  for (int i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const Vec3 q = p.cwiseAbs() - half;  // exact box SDF from q
    const float exact = q.maxCoeff() < 0 ? q.maxCoeff() : q.cwiseMax(0.0f).norm();
    // Inside, the medial axis is where two face distances tie: the field has a kink there.
    Eigen::Array3f s = -q.array();
    std::sort(s.data(), s.data() + 3);
    const bool near_medial = exact < 0 && s[1] - s[0] < 2 * pitch;
    // Outside an edge or corner the field curves with radius = the distance.
    const int out_axes = static_cast<int>((q.array() > 0).count());
    const bool near_edge = out_axes > 1 && exact < 2 * pitch;
    EXPECT_NEAR(g.value(p), exact, (near_medial || near_edge ? 0.5f : 0.1f) * pitch)
        << p.transpose();
    if (std::abs(exact) > pitch) {
      EXPECT_EQ(g.value(p) < 0, exact < 0);
    }
    const float grad_err = std::abs(g.gradient(p).norm() - 1.0f);
    // Inside off the medial axis and outside facing one side, the field is linear and the
    // interpolant exact.
    if ((exact < 0 && !near_medial) || out_axes == 1) {
      ++linear;
      EXPECT_NEAR(grad_err, 0.0f, 1e-3f) << p.transpose();
    } else if (out_axes > 1 && exact > 2 * pitch) {
      ++curved;
      curved_err_sum += grad_err;
      EXPECT_LT(grad_err, 0.15f) << p.transpose();
    }
  }
  EXPECT_GT(linear, 1000);
  EXPECT_GT(curved, 100);
  EXPECT_LT(curved_err_sum / curved, 0.03);
}

TEST(SdfGrid, OutsideTheGridIsConservative) {
  const float r = 0.05f;
  const SdfGrid g = SdfGrid::build(icosphere(r, 3), 0.005f, 0.005f);
  for (const float x : {0.1f, 0.2f, 1.0f}) {
    const Vec3 p(x, 0.01f, -0.02f);
    EXPECT_GE(g.value(p), p.norm() - r - 1e-4f);  // never below the true distance
    EXPECT_NEAR(g.value(p),
                (p.x() - g.origin().x() - g.pitch() * (g.dims().x() - 1)) +
                    g.value(Vec3(g.origin().x() + g.pitch() * (g.dims().x() - 1), 0.01f, -0.02f)),
                1e-5f);
    EXPECT_NEAR(g.gradient(p).x(), 1.0f, 1e-5f);
  }
  EXPECT_THROW(SdfGrid::build(TriangleMesh(), 0.01f, 0.0f), Error);
  EXPECT_THROW(SdfGrid::build(icosphere(r, 1), 0.0f, 0.0f), Error);
}

TEST(SdfGrid, HoledSphereKeepsItsSign) {
  TriangleMesh m = icosphere(0.05f, 3);
  Faces f = m.faces.bottomRows(m.num_faces() - 1);  // drop face 0
  m.faces = f;
  const SdfGrid g = SdfGrid::build(m, 0.004f, 0.008f);
  long wrong = 0, total = 0;
  for (int k = 0; k < g.dims().z(); ++k)
    for (int j = 0; j < g.dims().y(); ++j)
      for (int i = 0; i < g.dims().x(); ++i) {
        const Vec3 p = g.origin() + g.pitch() * Vec3(i, j, k);
        if (std::abs(p.norm() - 0.05f) < 0.002f) continue;
        ++total;
        wrong += (g.node(i, j, k) < 0) != (p.norm() < 0.05f);
      }
  EXPECT_GT(total, 10000);
  EXPECT_EQ(wrong, 0);
}

TEST(SdfGrid, MirroredInXIsTheFieldOfTheMirroredObject) {
  // A box off the yz-plane: the mirrored field is negative where the mirrored box is (x < 0)
  // and equals the original field at the mirrored point, with the gradient mirrored too.
  TriangleMesh b = box(Vec3(0.04f, 0.03f, 0.02f));
  b.vertices.col(0).array() += 0.05f;
  b.vertices.col(1).array() += 0.01f;
  const SdfGrid g = SdfGrid::build(b, 0.002f, 0.01f);
  const SdfGrid m = g.mirrored_x();
  EXPECT_EQ(m.dims(), g.dims());
  EXPECT_LT(m.value(Vec3(-0.05f, 0.01f, 0.0f)), -0.009f);
  EXPECT_GT(m.value(Vec3(0.05f, 0.01f, 0.0f)), 0.05f);
  std::mt19937 rng(4);
  const Points pts = random_points(500, rng, Vec3(0.0f, -0.04f, -0.04f), Vec3(0.1f, 0.06f, 0.04f));
  const Vec3 flip(-1, 1, 1);
  for (int i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const Vec3 q = p.cwiseProduct(flip);
    EXPECT_NEAR(m.value(q), g.value(p), 1e-6f) << p.transpose();
    EXPECT_LT((m.gradient(q) - g.gradient(p).cwiseProduct(flip)).norm(), 1e-4f) << p.transpose();
  }
}

TEST(SdfGrid, LowerBoundNeverExceedsTheDistance) {
  // A 2 cm ball in a grid padded by 5 mm: at points up to 10 cm away (most outside the grid)
  // the bound stays below the exact distance |p| − r (up to the interpolation error inside),
  // and outside the grid it is at least the distance to the grid box.
  const float r = 0.02f, pitch = 0.001f;
  const SdfGrid g = SdfGrid::build(icosphere(r, 4), pitch, 0.005f);
  std::mt19937 rng(6);
  const Points pts = random_points(2000, rng, Vec3::Constant(-0.1f), Vec3::Constant(0.1f));
  int outside = 0;
  for (int i = 0; i < pts.rows(); ++i) {
    const Vec3 p = pts.row(i).transpose();
    const float lb = g.lower_bound(p);
    EXPECT_LE(lb, p.norm() - r + 0.2f * pitch) << p.transpose();
    const Vec3 gmax = g.origin() + pitch * (g.dims().array() - 1).cast<float>().matrix();
    const float to_box = (p - p.cwiseMax(g.origin()).cwiseMin(gmax)).norm();
    if (to_box > 0) {
      ++outside;
      EXPECT_GE(lb, to_box - 1e-6f) << p.transpose();
    } else {
      EXPECT_EQ(lb, g.value(p));
    }
  }
  EXPECT_GT(outside, 1000);
}

TEST(SdfGrid, NodesHoldTheExactDistance) {
  // Every node is the exact distance to the mesh, signed (build searches with its row
  // neighbour's distance as a bound, which must not change an answer).
  const MeshQuery q(tilted_box());
  const float pitch = 0.004f;
  const SdfGrid g = SdfGrid::build(q, pitch, 0.01f);
  const Eigen::Vector3i n = g.dims();
  int checked = 0;
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const Vec3 p = g.origin() + pitch * Vec3(static_cast<float>(i), static_cast<float>(j),
                                                 static_cast<float>(k));
        const float v = g.values()[static_cast<size_t>((k * n.y() + j) * n.x() + i)];
        ASSERT_EQ(std::abs(v), q.closest_point(p).distance) << i << ' ' << j << ' ' << k;
        ++checked;
      }
  EXPECT_GT(checked, 1000);
}

TEST(SdfGrid, ABandKeepsInsideAndNearNodesExact) {
  // With a band, outside nodes farther than it hold the band (a lower bound of their
  // distance) and the rest hold what the exact grid holds.
  const MeshQuery q(tilted_box());
  const float pitch = 0.003f, band = 0.008f;
  const SdfGrid exact = SdfGrid::build(q, pitch, 0.02f);
  const SdfGrid banded = SdfGrid::build(q, pitch, 0.02f, band);
  ASSERT_EQ(banded.dims(), exact.dims());
  int clamped = 0, inside = 0;
  for (size_t n = 0; n < exact.values().size(); ++n) {
    const float e = exact.values()[n], b = banded.values()[n];
    if (e < band) {
      ASSERT_EQ(b, e) << "node " << n;
      inside += e < 0;
    } else {
      ASSERT_EQ(b, band) << "node " << n << " at " << e;
      ++clamped;
    }
  }
  EXPECT_GT(clamped, 1000);  // the padding reaches 2 cm out
  EXPECT_GT(inside, 100);
  EXPECT_THROW(SdfGrid::build(q, pitch, 0.02f, 0.0f), Error);
}
