/// @file
/// @brief make_open_hand: meshing, simplification and rigging of the open hand (docs/HAND.md).
#include "gears/hand/open_hand.hpp"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/geometry/marching_cubes.hpp"
#include "open_hand_internal.hpp"

namespace gears {

using namespace open_hand_detail;

namespace {

// ---------------------------------------------------------------- surface

ScalarGrid sample_field(const Skeleton& s, float h) {
  Eigen::AlignedBox3f box;
  for (int j = 1; j < kNumSkinJoints; ++j) {
    const OpenHandBone& b = s.bones[j];
    const float r = std::max(b.ra, b.rb);
    box.extend(b.a - Vec3::Constant(r));
    box.extend(b.a + Vec3::Constant(r));
    box.extend(b.b - Vec3::Constant(r));
    box.extend(b.b + Vec3::Constant(r));
  }
  const Palm& m = s.palm;
  box.extend(Vec3(m.x_prox, m.y_centre - m.half_thickness, m.z_centre - m.half_width_dist));
  box.extend(Vec3(m.line_x0 - std::abs(m.line_dxdz) * m.half_width_dist,
                  m.y_centre + m.half_thickness, m.z_centre + m.half_width_dist));
  const float margin = 4.0f * h;
  ScalarGrid g;
  g.spacing = h;
  g.origin = box.min() - Vec3::Constant(margin);
  const Vec3 size = box.sizes() + Vec3::Constant(2.0f * margin);
  for (int a = 0; a < 3; ++a) g.dims[a] = static_cast<int>(std::ceil(size[a] / h)) + 1;
  g.values.resize(static_cast<size_t>(g.dims.prod()));
  size_t n = 0;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i)
        g.values[n++] =
            hand_field(s, g.origin + h * Vec3(static_cast<float>(i), static_cast<float>(j),
                                              static_cast<float>(k)));
  return g;
}

// Every edge in exactly two faces, walked once each way, and every vertex's faces one fan.
bool closed_manifold(const Faces& F, int num_verts) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (++directed[{F(f, c), F(f, (c + 1) % 3)}] > 1) return false;
  for (const auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) return false;
  std::vector<std::map<int, int>> link(num_verts);
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) link[F(f, c)][F(f, (c + 1) % 3)] = F(f, (c + 2) % 3);
  for (const auto& l : link) {
    if (l.empty()) continue;
    const int start = l.begin()->first;
    int a = start;
    size_t steps = 0;
    do {
      auto it = l.find(a);
      if (it == l.end()) return false;
      a = it->second;
    } while (++steps <= l.size() && a != start);
    if (a != start || steps != l.size()) return false;
  }
  return true;
}

std::string manifold_report(const Points& V, const Faces& F, int num_verts) {
  std::map<std::pair<int, int>, int> directed;
  int dup = 0, unmatched = 0;
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (++directed[{F(f, c), F(f, (c + 1) % 3)}] > 1) ++dup;
  std::string where;
  for (const auto& [e, n] : directed) {
    if (!directed.count({e.second, e.first})) ++unmatched;
    if (n > 1)
      where += " at (" + std::to_string(V(e.first, 0)) + "," + std::to_string(V(e.first, 1)) + "," +
               std::to_string(V(e.first, 2)) + ")";
  }
  int degenerate = 0;
  for (int f = 0; f < F.rows(); ++f)
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2)) ++degenerate;
  return "duplicate directed edges " + std::to_string(dup) + ", unmatched " +
         std::to_string(unmatched) + ", degenerate faces " + std::to_string(degenerate) + ", V " +
         std::to_string(num_verts) + ", F " + std::to_string(F.rows()) + where;
}

// Largest simplification error allowed, relative to the mesh extent (~0.2 mm on a hand);
// the vertex target, not this bound, normally stops the simplifier.
constexpr float kSimplifyError = 0.01f;

// Simplifies to about `target_vertices` with meshoptimizer and drops unused vertices
// (keeping their order). Tries a few nearby targets if an attempt breaks manifoldness.
void simplify(Points& V, Faces& F, int target_vertices) {
  std::vector<unsigned int> idx(F.data(), F.data() + F.size());
  for (int attempt = 0; attempt < 8; ++attempt) {
    // A closed triangle mesh has F ≈ 2V.
    const size_t target = static_cast<size_t>(6 * (target_vertices + 5 * attempt));
    std::vector<unsigned int> out(idx.size());
    float err = 0.0f;
    out.resize(meshopt_simplify(out.data(), idx.data(), idx.size(), V.data(),
                                static_cast<size_t>(V.rows()), sizeof(float) * 3, target,
                                kSimplifyError, 0, &err));
    // Edge collapses can fold a pair of triangles onto each other (same three vertices,
    // opposite orientation): a zero-volume flap. Removing both faces keeps the rest closed.
    {
      std::map<std::array<unsigned int, 3>, std::vector<size_t>> by_set;
      for (size_t t = 0; t < out.size() / 3; ++t) {
        std::array<unsigned int, 3> key = {out[3 * t], out[3 * t + 1], out[3 * t + 2]};
        std::sort(key.begin(), key.end());
        by_set[key].push_back(t);
      }
      std::vector<bool> drop(out.size() / 3, false);
      int flaps = 0;
      for (const auto& [key, list] : by_set)
        if (list.size() == 2) drop[list[0]] = drop[list[1]] = true, ++flaps;
      if (flaps > 0) {
        std::vector<unsigned int> kept;
        for (size_t t = 0; t < drop.size(); ++t)
          if (!drop[t]) kept.insert(kept.end(), out.begin() + 3 * t, out.begin() + 3 * t + 3);
        out.swap(kept);
      }
    }
    std::vector<int> remap(V.rows(), -1);
    for (unsigned int v : out) remap[v] = 0;
    int n = 0;
    for (int v = 0; v < V.rows(); ++v)
      if (remap[v] == 0) remap[v] = n++;
    Faces Fs(static_cast<Eigen::Index>(out.size() / 3), 3);
    for (size_t i = 0; i < out.size(); ++i)
      Fs(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) = remap[out[i]];
    if (!closed_manifold(Fs, n)) {
      log_warn("open hand: simplification attempt " + std::to_string(attempt) + " with " +
               std::to_string(n) + " vertices broke manifoldness: " + manifold_report(V, Fs, n));
      continue;
    }
    Points Vs(n, 3);
    for (int v = 0; v < V.rows(); ++v)
      if (remap[v] >= 0) Vs.row(remap[v]) = V.row(v);
    V = std::move(Vs);
    F = std::move(Fs);
    return;
  }
  GEARS_FAIL("open hand: simplification did not keep the mesh closed and manifold; try another ",
             "--vertices or grid spacing");
}

// Moves p onto the implicit surface by Newton steps along the field's gradient.
Vec3 project_to_surface(const Skeleton& s, Vec3 p, float h) {
  for (int it = 0; it < 3; ++it) {
    const float f = hand_field(s, p);
    Vec3 g;
    for (int a = 0; a < 3; ++a) {
      Vec3 d = Vec3::Zero();
      d[a] = 0.25f * h;
      g[a] = (hand_field(s, p + d) - hand_field(s, p - d)) / (0.5f * h);
    }
    const float g2 = g.squaredNorm();
    if (g2 < 1e-12f) break;
    p -= (f / g2) * g;
  }
  return p;
}

// Edge collapse leaves long thin triangles where the surface is flat in one direction (along
// a finger), which skin badly at the joints. Splitting the longest edges (new vertices on the
// surface) up to the vertex budget, then relaxing tangentially, evens the sampling. Edge
// splits keep a closed manifold closed and manifold.
void refine(const Skeleton& s, float h, Points& V, Faces& F, int target_vertices) {
  std::vector<Vec3> pos(V.rows());
  for (int v = 0; v < V.rows(); ++v) pos[v] = V.row(v).transpose();
  std::vector<std::array<int, 3>> tri(F.rows());
  for (int f = 0; f < F.rows(); ++f) tri[f] = {F(f, 0), F(f, 1), F(f, 2)};
  while (static_cast<int>(pos.size()) < target_vertices) {
    // Directed edge → face; each undirected edge once, longest first (ties by index).
    std::map<std::pair<int, int>, int> face_of;
    for (size_t f = 0; f < tri.size(); ++f)
      for (int c = 0; c < 3; ++c) face_of[{tri[f][c], tri[f][(c + 1) % 3]}] = static_cast<int>(f);
    std::vector<std::pair<float, std::pair<int, int>>> edges;
    for (const auto& [e, f] : face_of)
      if (e.first < e.second) edges.push_back({-(pos[e.first] - pos[e.second]).norm(), e});
    std::sort(edges.begin(), edges.end());
    std::vector<bool> touched(tri.size(), false);
    bool any = false;
    for (const auto& [neg_len, e] : edges) {
      if (static_cast<int>(pos.size()) >= target_vertices) break;
      const int f1 = face_of.at(e), f2 = face_of.at({e.second, e.first});
      if (touched[f1] || touched[f2]) continue;
      touched[f1] = touched[f2] = true;
      const int m = static_cast<int>(pos.size());
      pos.push_back(project_to_surface(s, 0.5f * (pos[e.first] + pos[e.second]), h));
      for (const int f : {f1, f2}) {
        // Rotate the face so it reads (a, b, c) with a → b the split edge.
        std::array<int, 3> t = tri[f];
        while (!((t[0] == e.first && t[1] == e.second) || (t[0] == e.second && t[1] == e.first)))
          t = {t[1], t[2], t[0]};
        tri[f] = {t[0], m, t[2]};
        tri.push_back({m, t[1], t[2]});
        touched.push_back(true);
      }
      any = true;
    }
    if (!any) break;
  }
  // Tangential relaxation: move each vertex towards its neighbours' centroid within its
  // tangent plane, then back onto the surface.
  const int n = static_cast<int>(pos.size());
  std::vector<std::vector<int>> nb(n);
  for (const auto& t : tri)
    for (int c = 0; c < 3; ++c) nb[t[c]].push_back(t[(c + 1) % 3]);
  for (int it = 0; it < 5; ++it) {
    std::vector<Vec3> next = pos;
    for (int v = 0; v < n; ++v) {
      Vec3 c = Vec3::Zero();
      for (int u : nb[v]) c += pos[u];
      c /= static_cast<float>(nb[v].size());
      const Vec3 p = pos[v];
      Vec3 g;
      for (int a = 0; a < 3; ++a) {
        Vec3 d = Vec3::Zero();
        d[a] = 0.25f * h;
        g[a] = hand_field(s, p + d) - hand_field(s, p - d);
      }
      const Vec3 normal = g.normalized();
      Vec3 step = 0.5f * (c - p);
      step -= step.dot(normal) * normal;
      next[v] = project_to_surface(s, p + step, h);
    }
    pos.swap(next);
  }
  V.resize(n, 3);
  for (int v = 0; v < n; ++v) V.row(v) = pos[v].transpose();
  F.resize(static_cast<Eigen::Index>(tri.size()), 3);
  for (size_t f = 0; f < tri.size(); ++f)
    for (int c = 0; c < 3; ++c) F(static_cast<Eigen::Index>(f), c) = tri[f][c];
}

// ---------------------------------------------------------------- rig

std::vector<std::vector<int>> vertex_neighbours(const Faces& F, int num_verts) {
  std::vector<std::vector<int>> nb(num_verts);
  for (int f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) nb[F(f, c)].push_back(F(f, (c + 1) % 3));
  for (auto& n : nb) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  return nb;
}

// Skinning weights: each vertex starts on its nearest part, softly shared with that part's
// chain neighbours by distance (so a knuckle blends its two bones, never a neighbouring
// finger), then diffused over the mesh so the blend is smooth along the surface and cannot
// jump across the gap between fingers.
MatrixXfR skinning_weights(const Skeleton& s, const Points& V, const Faces& F,
                           std::vector<int>& primary) {
  const int n = static_cast<int>(V.rows());
  const float tau = 0.003f * s.palm_scale.x();
  MatrixXfR W = MatrixXfR::Zero(n, kNumSkinJoints);
  primary.assign(n, 0);
  for (int v = 0; v < n; ++v) {
    const std::array<float, kNumSkinJoints> d = part_distances(s, V.row(v).transpose());
    const int p = static_cast<int>(std::min_element(d.begin(), d.end()) - d.begin());
    primary[v] = p;
    for (int j = 0; j < kNumSkinJoints; ++j)
      if (chain_neighbours(p, j)) W(v, j) = std::exp(-(d[j] - d[p]) / tau);
    W.row(v) /= W.row(v).sum();
  }
  const auto nb = vertex_neighbours(F, n);
  for (int it = 0; it < 4; ++it) {
    MatrixXfR next = W;
    for (int v = 0; v < n; ++v) {
      Eigen::Matrix<float, 1, kNumSkinJoints> mean =
          Eigen::Matrix<float, 1, kNumSkinJoints>::Zero();
      for (int u : nb[v]) mean += W.row(u);
      next.row(v) = 0.5f * W.row(v) + 0.5f * mean / static_cast<float>(nb[v].size());
    }
    W = std::move(next);
  }
  for (int v = 0; v < n; ++v) {
    for (int j = 0; j < kNumSkinJoints; ++j)
      if (W(v, j) < 1e-4f) W(v, j) = 0.0f;  // sparse rows; negligible influence
    W.row(v) /= W.row(v).sum();
  }
  return W;
}

// Moves rest vertices from skeleton `s0` to `s1` the way the bones move: each part maps its
// region (the palm scales about the wrist; a capsule carries the point along its axis, rotates
// and scales the radial offset), and the skinning weights blend the parts' maps. Points keep
// their identity, so differences are per-vertex correspondences (no re-meshing).
Points deform(const Skeleton& s0, const Skeleton& s1, const Points& V, const MatrixXfR& W) {
  Points out = Points::Zero(V.rows(), 3);
  const Vec3 palm_ratio = s1.palm_scale.cwiseQuotient(s0.palm_scale);
  std::array<Mat3, kNumSkinJoints> R;
  for (int j = 1; j < kNumSkinJoints; ++j) {
    const Vec3 d0 = (s0.bones[j].b - s0.bones[j].a).normalized();
    const Vec3 d1 = (s1.bones[j].b - s1.bones[j].a).normalized();
    R[j] = Eigen::Quaternionf::FromTwoVectors(d0, d1).toRotationMatrix();
  }
  for (int v = 0; v < V.rows(); ++v) {
    const Vec3 p = V.row(v).transpose();
    Vec3 q = Vec3::Zero();
    for (int j = 0; j < kNumSkinJoints; ++j) {
      const float w = W(v, j);
      if (w == 0.0f) continue;
      if (j == 0) {
        q += w * palm_ratio.cwiseProduct(p);
        continue;
      }
      const OpenHandBone &b0 = s0.bones[j], &b1 = s1.bones[j];
      const Vec3 ab = b0.b - b0.a;
      const float t = std::clamp((p - b0.a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
      const Vec3 axis0 = b0.a + t * ab;
      const float r0 = b0.ra + t * (b0.rb - b0.ra), r1 = b1.ra + t * (b1.rb - b1.ra);
      q += w * (b1.a + t * (b1.b - b1.a) + (r1 / r0) * (R[j] * (p - axis0)));
    }
    out.row(v) = q.transpose();
  }
  return out;
}

Eigen::VectorXf betas_unit(int k, float value) {
  Eigen::VectorXf b = Eigen::VectorXf::Zero(kOpenHandBetas);
  b[k] = value;
  return b;
}

// Lawson–Hanson non-negative least squares: min ‖A x − b‖ subject to x ≥ 0.
Eigen::VectorXd nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const int n = static_cast<int>(A.cols());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(n, false);
  for (int outer = 0; outer < 3 * n; ++outer) {
    const Eigen::VectorXd grad = A.transpose() * (b - A * x);
    int best = -1;
    double best_g = 1e-12;
    for (int i = 0; i < n; ++i)
      if (!passive[i] && grad[i] > best_g) best_g = grad[i], best = i;
    if (best < 0) break;
    passive[best] = true;
    for (int inner = 0; inner < 3 * n; ++inner) {
      std::vector<int> P;
      for (int i = 0; i < n; ++i)
        if (passive[i]) P.push_back(i);
      Eigen::MatrixXd Ap(A.rows(), static_cast<Eigen::Index>(P.size()));
      for (size_t c = 0; c < P.size(); ++c) Ap.col(static_cast<Eigen::Index>(c)) = A.col(P[c]);
      const Eigen::VectorXd z = Ap.colPivHouseholderQr().solve(b);
      if (z.minCoeff() > 0.0) {
        x.setZero();
        for (size_t c = 0; c < P.size(); ++c) x[P[c]] = z[static_cast<Eigen::Index>(c)];
        break;
      }
      double alpha = 1.0;
      for (size_t c = 0; c < P.size(); ++c) {
        const double zc = z[static_cast<Eigen::Index>(c)];
        if (zc <= 0.0) alpha = std::min(alpha, x[P[c]] / (x[P[c]] - zc));
      }
      for (size_t c = 0; c < P.size(); ++c)
        x[P[c]] += alpha * (z[static_cast<Eigen::Index>(c)] - x[P[c]]);
      for (size_t c = 0; c < P.size(); ++c)
        if (x[P[c]] <= 1e-14) x[P[c]] = 0.0, passive[P[c]] = false;
    }
  }
  return x;
}

// J_regressor: per joint, a convex combination of nearby vertices on its two bones, solved
// so it gives the rest joint and each shape component's joint motion (so regressing any
// shaped template reproduces the shaped skeleton).
MatrixXfR joint_regressor(const Points& V, const MatrixXfR& S, const Skeleton& s0,
                          const std::array<Points, kOpenHandBetas>& dJ) {
  const int n = static_cast<int>(V.rows());
  MatrixXfR Jr = MatrixXfR::Zero(kNumSkinJoints, n);
  constexpr int kCandidates = 150;
  // Rows: the rest joint (offsets from it, so Σw = 1 is independent of position; weighted
  // most), each component's joint motion, Σw = 1, and a small pull towards equal weights
  // (a unique, spread-out solution).
  constexpr double kRest = 10.0, kSum = 10.0, kReg = 1e-4;
  for (int j = 0; j < kNumSkinJoints; ++j) {
    const Vec3 J = s0.joints[j];
    // Candidates: the vertices around the joint (within a few bone radii; the wrist takes
    // the palm's proximal end), nearest first. The reach grows until the joint and its shape
    // motions are matched (a thin palm may leave a joint outside the nearest vertices' hull).
    const float base = j == 0 ? 0.015f * s0.palm_scale.x() : s0.bones[j].ra;
    Eigen::VectorXd best_w;
    std::vector<std::pair<float, int>> best_cand;
    double best_res = 1e30;
    for (const float mult : {2.0f, 2.5f, 3.0f, 3.5f}) {
      const float reach = mult * base;
      std::vector<std::pair<float, int>> cand;
      for (int v = 0; v < n; ++v) {
        const float d2 = (V.row(v).transpose() - J).squaredNorm();
        if (d2 < reach * reach) cand.push_back({d2, v});
      }
      if (cand.size() < 12) continue;
      std::sort(cand.begin(), cand.end());
      cand.resize(std::min<size_t>(cand.size(), kCandidates));
      const int m = static_cast<int>(cand.size());
      const int rows = 3 + 3 * kOpenHandBetas + 1 + m;
      Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, m);
      Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
      for (int c = 0; c < m; ++c) {
        const int v = cand[c].second;
        for (int a = 0; a < 3; ++a) {
          A(a, c) = kRest * (V(v, a) - J[a]);
          for (int k = 0; k < kOpenHandBetas; ++k) A(3 + 3 * k + a, c) = S(3 * v + a, k);
        }
        A(3 + 3 * kOpenHandBetas, c) = kSum;
        A(4 + 3 * kOpenHandBetas + c, c) = kReg;
      }
      for (int a = 0; a < 3; ++a)
        for (int k = 0; k < kOpenHandBetas; ++k) b[3 + 3 * k + a] = dJ[k](j, a);
      b[3 + 3 * kOpenHandBetas] = kSum;
      for (int c = 0; c < m; ++c) b[4 + 3 * kOpenHandBetas + c] = kReg / m;
      Eigen::VectorXd w = nnls(A, b);
      w /= w.sum();
      // Worst error in metres: the rest joint, or one unit of any component.
      const Eigen::VectorXd r = (A * w - b).head(3 + 3 * kOpenHandBetas);
      double res = r.head(3).norm() / kRest;
      for (int k = 0; k < kOpenHandBetas; ++k) res = std::max(res, r.segment(3 + 3 * k, 3).norm());
      if (res < best_res) best_res = res, best_w = w, best_cand = cand;
      if (res < 2e-5) break;
    }
    GEARS_CHECK(best_w.size() > 0, "open hand: too few vertices around joint ", j);
    const Eigen::VectorXd& w = best_w;
    const auto& cand = best_cand;
    const int m = static_cast<int>(cand.size());
    for (int c = 0; c < m; ++c) Jr(j, cand[c].second) = static_cast<float>(w[c]);
  }
  return Jr;
}

// Joint limits (15,3,2) on the axis-angle components (x, y, z) of each local rotation, in
// the rest (parent) frame as pose_hand applies them. Right hand, fingers along −x, palm −y:
// flexion (curling towards the palm) turns −x towards −y, a positive rotation about +z;
// abduction (spreading in the palm plane) is about y (positive towards the thumb, +z); twist
// is about the bone, x. The thumb's axes are its own (flexion across the palm towards the
// little finger, abduction about the pad's normal, twist about the bone); its limits are the
// axis-aligned bounds of its anatomical range box.
MatrixXfR joint_limits(const Skeleton& s) {
  MatrixXfR L(45, 2);
  auto set = [&](int joint, const Vec3& lo, const Vec3& hi) {
    for (int a = 0; a < 3; ++a) {
      L(3 * (joint - 1) + a, 0) = lo[a];
      L(3 * (joint - 1) + a, 1) = hi[a];
    }
  };
  // Radians, (twist x, abduction y, flexion z): MCP −20°..90° flexion, ±20° spread (the
  // pinky a little more), PIP 0..100°, DIP −5..80° (American Academy of Orthopaedic Surgeons
  // normal ranges of motion, rounded).
  for (int mcp : {1, 4, 7, 10}) {
    const float spread_lo = mcp == 7 ? -0.45f : -0.35f, spread_hi = mcp == 7 ? 0.30f : 0.35f;
    set(mcp, Vec3(-0.15f, spread_lo, -0.35f), Vec3(0.15f, spread_hi, 1.57f));
    set(mcp + 1, Vec3(-0.10f, -0.08f, -0.05f), Vec3(0.10f, 0.08f, 1.75f));
    set(mcp + 2, Vec3(-0.10f, -0.08f, -0.09f), Vec3(0.10f, 0.08f, 1.40f));
  }
  // Thumb (flexion, abduction, twist) ranges per joint: CMC, MCP, IP.
  const std::array<Vec3, 3> lo = {Vec3(-0.35f, -0.40f, -0.30f), Vec3(-0.10f, -0.15f, -0.15f),
                                  Vec3(-0.20f, -0.08f, -0.10f)};
  const std::array<Vec3, 3> hi = {Vec3(0.80f, 0.60f, 0.40f), Vec3(1.00f, 0.15f, 0.15f),
                                  Vec3(1.40f, 0.08f, 0.10f)};
  for (int k = 0; k < 3; ++k) {
    const int j = 13 + k;
    const Mat3 axes = joint_axes(s, j);
    Vec3 l = Vec3::Zero(), h = Vec3::Zero();
    for (int i = 0; i < 3; ++i) {
      const Vec3 a0 = lo[k][i] * axes.col(i), a1 = hi[k][i] * axes.col(i);
      l += a0.cwiseMin(a1);
      h += a0.cwiseMax(a1);
    }
    set(j, l, h);
  }
  return L;
}

}  // namespace

HandModel make_open_hand(const OpenHandOptions& options) {
  GEARS_CHECK(options.side == "right" || options.side == "left", "open hand: side '", options.side,
              "' is not 'right' or 'left'");
  GEARS_CHECK(options.target_vertices >= 1000 && options.target_vertices <= 3000,
              "open hand: target_vertices ", options.target_vertices, " is outside 1,000–3,000");
  GEARS_CHECK(options.grid_spacing >= 0.0005f && options.grid_spacing <= 0.004f,
              "open hand: grid spacing ", options.grid_spacing,
              " m is outside 0.0005–0.004 (metres)");
  const Eigen::VectorXf zero = Eigen::VectorXf::Zero(kOpenHandBetas);
  const Skeleton s0 = make_skeleton(params_for(options, zero));

  Points V;
  Faces F;
  marching_cubes(sample_field(s0, options.grid_spacing), V, F);
  GEARS_CHECK(closed_manifold(F, static_cast<int>(V.rows())),
              "open hand: marching cubes gave an open mesh (internal error)");
  simplify(V, F, options.target_vertices / 2);
  refine(s0, options.grid_spacing, V, F, options.target_vertices);
  GEARS_CHECK(closed_manifold(F, static_cast<int>(V.rows())),
              "open hand: refinement gave an open mesh (internal error)");

  HandModel m;
  m.v_template = V;
  m.faces = F;
  std::vector<int> primary;
  m.weights = skinning_weights(s0, V, F, primary);

  // Shape components: the mesh carried by the skeleton at β_k = ±1 (central difference; each
  // part's map is affine in a single parameter, so this is the exact derivative).
  const int n = static_cast<int>(V.rows());
  m.shapedirs.resize(3 * n, kOpenHandBetas);
  std::array<Points, kOpenHandBetas> dJ;
  for (int k = 0; k < kOpenHandBetas; ++k) {
    const Skeleton sp = make_skeleton(params_for(options, betas_unit(k, 1.0f)));
    const Skeleton sm = make_skeleton(params_for(options, betas_unit(k, -1.0f)));
    const Points d = 0.5f * (deform(s0, sp, V, m.weights) - deform(s0, sm, V, m.weights));
    m.shapedirs.col(k) = Eigen::Map<const Eigen::VectorXf>(d.data(), 3 * n);
    dJ[k].resize(kNumSkinJoints, 3);
    for (int j = 0; j < kNumSkinJoints; ++j)
      dJ[k].row(j) = 0.5f * (sp.joints[j] - sm.joints[j]).transpose();
  }
  m.posedirs = MatrixXfR::Zero(3 * n, 9 * (kNumSkinJoints - 1));
  m.J_regressor = joint_regressor(V, m.shapedirs, s0, dJ);
  for (int k = 0; k < kNumSkinJoints; ++k) m.parents[k] = kJointParents[k];

  // Tip vertices (thumb, index, middle, ring, pinky): the most distal vertex of each distal
  // phalanx along its bone.
  constexpr std::array<int, kNumFingers> kDistal = {15, 3, 6, 12, 9};
  for (int f = 0; f < kNumFingers; ++f) {
    const OpenHandBone& b = s0.bones[kDistal[f]];
    const Vec3 dir = (b.b - b.a).normalized();
    float best = -1e9f;
    for (int v = 0; v < n; ++v) {
      if (primary[v] != kDistal[f]) continue;
      const float t = (V.row(v).transpose() - b.a).dot(dir);
      if (t > best) best = t, m.tip_vertex_ids[f] = v;
    }
  }
  m.joint_limits = joint_limits(s0);
  m.side = "right";
  m.validate("open hand");
  return options.side == "left" ? m.mirrored() : m;
}

Points open_hand_joints(const OpenHandOptions& options, const Eigen::VectorXf& betas) {
  const Eigen::VectorXf zero = Eigen::VectorXf::Zero(kOpenHandBetas);
  const Skeleton s0 = make_skeleton(params_for(options, zero));
  (void)params_for(options, betas);  // checks the size
  Points J(kNumSkinJoints, 3);
  for (int j = 0; j < kNumSkinJoints; ++j) J.row(j) = s0.joints[j].transpose();
  for (int k = 0; k < betas.size(); ++k) {
    if (betas[k] == 0.0f) continue;
    const Skeleton sp = make_skeleton(params_for(options, betas_unit(k, 1.0f)));
    const Skeleton sm = make_skeleton(params_for(options, betas_unit(k, -1.0f)));
    for (int j = 0; j < kNumSkinJoints; ++j)
      J.row(j) += 0.5f * betas[k] * (sp.joints[j] - sm.joints[j]).transpose();
  }
  if (options.side == "left") J.col(0) *= -1.0f;
  return J;
}

Mat3 open_hand_joint_axes(const OpenHandOptions& options, int joint) {
  Mat3 axes = joint_axes(make_skeleton(params_for(options, Eigen::VectorXf())), joint);
  // M R(a) M = R((a_x, −a_y, −a_z)) for the mirror M = diag(−1, 1, 1).
  if (options.side == "left") axes.bottomRows(2) *= -1.0f;
  return axes;
}

std::vector<OpenHandBone> open_hand_bones(const OpenHandOptions& options) {
  const Skeleton s = make_skeleton(params_for(options, Eigen::VectorXf()));
  std::vector<OpenHandBone> bones(s.bones.begin() + 1, s.bones.end());
  if (options.side == "left")
    for (OpenHandBone& b : bones) b.a.x() *= -1.0f, b.b.x() *= -1.0f;
  return bones;
}

}  // namespace gears
