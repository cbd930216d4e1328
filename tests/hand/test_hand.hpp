/// @file
/// @brief A small fixture hand for the hand tests: MANO topology, a few vertices per bone.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "gears/core/joints.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears::test {

/// Rest skeleton of the fixture (21 joints, DESIGN §3 order): fingers along −x, thumb towards
/// +z, a right hand in MANO's axes.
inline Points fixture_skeleton() {
  Points j(kNumJoints, 3);
  j.row(0) << 0, 0, 0;
  // Four fingers: knuckle x, z, and three phalanx lengths (the last ends at the tip).
  struct Finger {
    int a, b, c, tip;
    float x, z, l1, l2, l3;
  };
  const Finger fingers[4] = {{1, 2, 3, 17, -0.090f, 0.025f, 0.040f, 0.025f, 0.020f},
                             {4, 5, 6, 18, -0.095f, 0.005f, 0.045f, 0.028f, 0.022f},
                             {7, 8, 9, 20, -0.080f, -0.035f, 0.030f, 0.020f, 0.018f},
                             {10, 11, 12, 19, -0.088f, -0.015f, 0.042f, 0.027f, 0.021f}};
  for (const Finger& f : fingers) {
    j.row(f.a) << f.x, 0.002f, f.z;
    j.row(f.b) << f.x - f.l1, 0.001f, f.z;
    j.row(f.c) << f.x - f.l1 - f.l2, 0.0f, f.z;
    j.row(f.tip) << f.x - f.l1 - f.l2 - f.l3, -0.002f, f.z;
  }
  j.row(13) << -0.025f, -0.010f, 0.030f;
  j.row(14) << -0.050f, -0.015f, 0.050f;
  j.row(15) << -0.070f, -0.015f, 0.062f;
  j.row(16) << -0.090f, -0.016f, 0.072f;
  return j;
}

/// Builds the fixture: a ring of 4 vertices around every skinned joint (the regressor
/// averages it, so it reproduces the joints for every shape), a ring at every bone's middle,
/// one vertex per tip (rigidly on the finger's last joint, no pose blend, so the tips follow
/// the skeleton exactly), smooth weights, 2 shape components, random small pose blend
/// shapes, a random PCA basis and asymmetric joint limits.
inline HandModel make_test_hand(unsigned seed = 7) {
  const Points skel = fixture_skeleton();
  std::vector<Vec3> verts;
  std::vector<std::array<float, kNumSkinJoints>> w;
  std::vector<Vec3> ring_centre;
  std::vector<std::array<int, 4>> joint_ring(kNumSkinJoints), mid_ring(kNumJoints);
  const float r = 0.008f;

  // The bone leaving joint k (towards its first child), for the ring orientation.
  auto bone_dir = [&](int k) -> Vec3 {
    if (k == 0) return Vec3(-1, 0, 0);
    for (int c = 0; c < kNumJoints; ++c)
      if (kJointParents[c] == k) return (skel.row(c) - skel.row(k)).transpose().normalized();
    return Vec3(-1, 0, 0);
  };
  auto add_ring = [&](const Vec3& centre, const Vec3& d, std::array<float, kNumSkinJoints> wt) {
    const Vec3 e1 = d.cross(Vec3(0, 1, 0)).normalized();
    const Vec3 e2 = d.cross(e1).normalized();
    std::array<int, 4> ids{};
    const Vec3 offs[4] = {e1, e2, -e1, -e2};
    for (int i = 0; i < 4; ++i) {
      ids[i] = static_cast<int>(verts.size());
      verts.push_back(centre + r * offs[i]);
      w.push_back(wt);
      ring_centre.push_back(centre);
    }
    return ids;
  };
  for (int k = 0; k < kNumSkinJoints; ++k) {
    std::array<float, kNumSkinJoints> wt{};
    if (k == 0) {
      wt[0] = 1;
    } else {
      wt[kJointParents[k]] = 0.4f;
      wt[k] = 0.6f;
    }
    joint_ring[k] = add_ring(skel.row(k).transpose(), bone_dir(k), wt);
  }
  std::array<int, kNumFingers> tips{};
  for (int c = 1; c < kNumJoints; ++c) {
    const int p = kJointParents[c];
    std::array<float, kNumSkinJoints> wt{};
    wt[p] = 1;
    const Vec3 a = skel.row(p).transpose(), b = skel.row(c).transpose();
    mid_ring[c] = add_ring(0.5f * (a + b), (b - a).normalized(), wt);
  }
  for (int i = 0; i < kNumFingers; ++i) {
    const int tj = kTipJoints[i];
    std::array<float, kNumSkinJoints> wt{};
    wt[kJointParents[tj]] = 1;
    tips[i] = static_cast<int>(verts.size());
    verts.push_back(skel.row(tj).transpose());
    w.push_back(wt);
    ring_centre.push_back(skel.row(tj).transpose());
  }

  HandModel m;
  const int V = static_cast<int>(verts.size());
  m.v_template.resize(V, 3);
  m.weights.resize(V, kNumSkinJoints);
  for (int v = 0; v < V; ++v) {
    m.v_template.row(v) = verts[v].transpose();
    for (int k = 0; k < kNumSkinJoints; ++k) m.weights(v, k) = w[v][k];
  }
  m.J_regressor = MatrixXfR::Zero(kNumSkinJoints, V);
  for (int k = 0; k < kNumSkinJoints; ++k)
    for (int id : joint_ring[k]) m.J_regressor(k, id) = 0.25f;

  // Tubes: joint ring of the parent → bone mid ring → joint ring of the child (or tip fan).
  std::vector<std::array<int, 3>> tris;
  auto strip = [&](const std::array<int, 4>& a, const std::array<int, 4>& b) {
    for (int i = 0; i < 4; ++i) {
      const int i1 = (i + 1) % 4;
      tris.push_back({a[i], b[i], b[i1]});
      tris.push_back({a[i], b[i1], a[i1]});
    }
  };
  for (int c = 1; c < kNumJoints; ++c) {
    strip(joint_ring[kJointParents[c]], mid_ring[c]);
    if (c < kNumSkinJoints) {
      strip(mid_ring[c], joint_ring[c]);
    } else {
      const int tip = tips[c - kNumSkinJoints];
      for (int i = 0; i < 4; ++i) tris.push_back({mid_ring[c][i], tip, mid_ring[c][(i + 1) % 4]});
    }
  }
  m.faces.resize(static_cast<int>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f)
    for (int c = 0; c < 3; ++c) m.faces(static_cast<int>(f), c) = tris[f][c];

  // Shape 0: uniform scale about the wrist. Shape 1: longer along x and thicker.
  m.shapedirs = MatrixXfR::Zero(3 * V, 2);
  for (int v = 0; v < V; ++v) {
    for (int c = 0; c < 3; ++c) {
      m.shapedirs(3 * v + c, 0) = 0.1f * m.v_template(v, c);
      m.shapedirs(3 * v + c, 1) = 0.3f * (m.v_template(v, c) - ring_centre[v][c]);
    }
    m.shapedirs(3 * v, 1) += 0.08f * m.v_template(v, 0);
  }

  std::mt19937 rng(seed);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  m.posedirs = MatrixXfR::Zero(3 * V, 135);
  for (int v = 0; v < V; ++v) {
    bool is_tip = false;
    for (int t : tips) is_tip = is_tip || t == v;
    if (is_tip) continue;
    for (int c = 0; c < 3; ++c)
      for (int p = 0; p < 135; ++p) m.posedirs(3 * v + c, p) = 1e-3f * n01(rng);
  }
  for (int k = 0; k < kNumSkinJoints; ++k) m.parents[k] = kJointParents[k];
  m.tip_vertex_ids = tips;

  m.joint_limits.resize(45, 2);
  for (int i = 0; i < 45; ++i) {
    m.joint_limits(i, 0) = -0.5f - 0.02f * static_cast<float>(i);
    m.joint_limits(i, 1) = 1.2f + 0.01f * static_cast<float>(i);
  }
  Eigen::MatrixXf g(45, 45);
  for (int i = 0; i < 45; ++i)
    for (int j = 0; j < 45; ++j) g(i, j) = n01(rng);
  const Eigen::MatrixXf q = Eigen::HouseholderQR<Eigen::MatrixXf>(g).householderQ();
  m.hands_components = q.topRows(12);  // MANO ships (45,45); fewer rows exercise the general case
  m.hands_mean.resize(45);
  for (int i = 0; i < 45; ++i) m.hands_mean[i] = 0.1f * n01(rng);
  m.side = "right";
  m.validate("test hand");
  return m;
}

/// The shipped open right hand, or nullptr when the open-hand generator has not produced it.
inline const HandModel* open_right_hand() {
  static const HandModel* hand = [] {
    const std::string p = std::string(GEARS_SOURCE_DIR) + "/assets/hands/open_right.npz";
    if (!std::filesystem::exists(p)) return static_cast<HandModel*>(nullptr);
    return new HandModel(HandModel::load(p));
  }();
  return hand;
}

/// A temporary file path under the build tree.
inline std::string temp_path(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(GEARS_BINARY_DIR) / "tmp_hand_tests";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

}  // namespace gears::test
