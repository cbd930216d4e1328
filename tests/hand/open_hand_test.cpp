/// @file
/// @brief The open hand: closed manifold surface, MANO axes, weights, regressor over shapes,
/// shape components, limits, mirroring, byte-identical assets, and posed sanity (fist, flat).
#include "gears/hand/open_hand.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "gears/core/error.hpp"
#include "gears/hand/pose_hand.hpp"
#include "geometry/geometry_test_util.hpp"

namespace gears {
namespace {

// One generation per side for the whole suite (about a second each).
const HandModel& hand(const std::string& side) {
  static std::map<std::string, HandModel> cache;
  auto it = cache.find(side);
  if (it == cache.end()) {
    OpenHandOptions o;
    o.side = side;
    it = cache.emplace(side, make_open_hand(o)).first;
  }
  return it->second;
}

std::string asset(const std::string& name) {
  return std::string(GEARS_SOURCE_DIR) + "/assets/hands/" + name;
}

std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Eigen::VectorXf random_betas(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  Eigen::VectorXf b(kOpenHandBetas);
  for (int k = 0; k < kOpenHandBetas; ++k) b[k] = n(rng);
  return b;
}

TEST(OpenHand, SurfaceIsAClosedOutwardManifoldSphereWithinBudget) {
  const HandModel& m = hand("right");
  EXPECT_GE(m.num_verts(), 1000);
  EXPECT_LE(m.num_verts(), 3000);
  const test::Topology t = test::topology(m.num_verts(), m.faces);
  EXPECT_EQ(t.bad_edges, 0);       // every edge in exactly two faces: no open edges
  EXPECT_EQ(t.same_direction, 0);  // consistently oriented
  EXPECT_EQ(t.bad_vertices, 0);    // no pinched vertices
  EXPECT_EQ(t.unused_vertices, 0);
  EXPECT_EQ(t.euler, 2);
  EXPECT_EQ(t.components, 1);
  // Outward: positive volume, and hand-sized (a slender adult hand; measured ≈ 260 cm³).
  const double vol = test::signed_volume(m.v_template, m.faces);
  EXPECT_GT(vol, 200e-6);
  EXPECT_LT(vol, 600e-6);
}

TEST(OpenHand, RestPoseHasManoAxes) {
  const HandModel& m = hand("right");
  const Points J = open_hand_joints({}, Eigen::VectorXf());
  // Fingers along −x: each chain's joints and tip go to smaller x.
  for (const auto& chain : kFingerChains) {
    for (int i = 1; i < 4; ++i) EXPECT_LT(J(chain[i], 0), J(chain[i - 1], 0) + 1e-6f);
  }
  // Tips (thumb, index, middle, ring, pinky): middle longest at about the hand length.
  Points tips(kNumFingers, 3);
  for (int f = 0; f < kNumFingers; ++f) tips.row(f) = m.v_template.row(m.tip_vertex_ids[f]);
  EXPECT_NEAR(tips(2, 0), -0.185f, 0.003f);
  EXPECT_EQ(static_cast<int>(m.v_template.col(0).minCoeff() == tips(2, 0)), 1);
  // Thumb towards +z, index next to it, pinky at −z.
  EXPECT_GT(tips(0, 2), 0.07f);
  EXPECT_GT(tips(1, 2), tips(2, 2));
  EXPECT_GT(tips(2, 2), tips(3, 2));
  EXPECT_GT(tips(3, 2), tips(4, 2));
  // Palm faces −y: the thumb (opposing across the palm) sits on the −y side, and flexing a
  // finger about its flexion axis (+z for a right hand) carries its tip to −y.
  EXPECT_LT(tips(0, 1), -0.02f);
  HandPose pose;
  pose.theta.row(4) = 1.2f * open_hand_joint_axes({}, 4).col(0).transpose();
  const PosedHand posed = pose_hand(m, pose);
  EXPECT_LT(posed.joints(18, 1), -0.06f);
  EXPECT_NEAR(open_hand_joint_axes({}, 4).col(0).z(), 1.0f, 1e-6f);
}

TEST(OpenHand, SkinningWeightsAreNormalisedAndSmooth) {
  const HandModel& m = hand("right");
  EXPECT_GE(m.weights.minCoeff(), 0.0f);
  for (int v = 0; v < m.num_verts(); ++v) ASSERT_NEAR(m.weights.row(v).sum(), 1.0f, 1e-5f) << v;
  // Smooth: no edge jumps between disjoint weights (L1 distance 2); the sharpest transitions
  // are the webs between fingers, where one finger's bone hands over to the next.
  float worst = 0.0f;
  for (int f = 0; f < m.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = m.faces(f, c), b = m.faces(f, (c + 1) % 3);
      worst = std::max(worst, (m.weights.row(a) - m.weights.row(b)).cwiseAbs().sum());
    }
  EXPECT_LT(worst, 1.2f);
  // Fingertips belong to their distal joint; the palm centre to the wrist.
  constexpr std::array<int, kNumFingers> kDistal = {15, 3, 6, 12, 9};
  for (int f = 0; f < kNumFingers; ++f)
    EXPECT_GT(m.weights(m.tip_vertex_ids[f], kDistal[f]), 0.9f) << f;
  int palm_vertex = 0;
  float best = 1e9f;
  for (int v = 0; v < m.num_verts(); ++v) {
    const float d = (m.v_template.row(v) - Eigen::RowVector3f(-0.04f, -0.016f, 0.0f)).norm();
    if (d < best) best = d, palm_vertex = v;
  }
  EXPECT_GT(m.weights(palm_vertex, 0), 0.75f);
}

TEST(OpenHand, RegressorReproducesTheSkeletonForEveryShape) {
  const HandModel& m = hand("right");
  EXPECT_GE(m.J_regressor.minCoeff(), 0.0f);
  for (int j = 0; j < kNumSkinJoints; ++j)
    EXPECT_NEAR(m.J_regressor.row(j).sum(), 1.0f, 1e-5f) << j;
  const Points rest = m.J_regressor * m.v_template;
  EXPECT_LT((rest - open_hand_joints({}, Eigen::VectorXf())).rowwise().norm().maxCoeff(), 1e-5f);
  std::mt19937 rng(3);
  float worst = 0.0f;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXf b = random_betas(rng);
    const Points J = rest_skeleton(m, b).topRows(kNumSkinJoints);
    worst = std::max(worst, (J - open_hand_joints({}, b)).rowwise().norm().maxCoeff());
  }
  EXPECT_LT(worst, 1e-3f) << "worst joint error " << worst << " m";
}

TEST(OpenHand, ShapeComponentsChangeWhatTheyName) {
  const HandModel& m = hand("right");
  ASSERT_EQ(m.num_betas(), kOpenHandBetas);
  EXPECT_EQ(m.posedirs.rows(), 3 * m.num_verts());
  EXPECT_EQ(m.posedirs.cols(), 135);
  EXPECT_EQ(m.posedirs.cwiseAbs().maxCoeff(), 0.0f);
  auto tips = [&](int k, float value) {
    Eigen::VectorXf b = Eigen::VectorXf::Zero(kOpenHandBetas);
    b[k] = value;
    return rest_skeleton(m, b);
  };
  const Points base = tips(0, 0.0f);
  // Size: +1σ makes the hand ~1.1 cm longer (middle tip), uniformly.
  EXPECT_NEAR(base(18, 0) - tips(0, 1.0f)(18, 0), 0.011f, 0.002f);
  // Palm width spreads the knuckles apart in z; palm length moves them along −x.
  const float spread = base(1, 2) - base(7, 2);
  EXPECT_GT(tips(1, 1.0f)(1, 2) - tips(1, 1.0f)(7, 2), spread + 0.002f);
  EXPECT_LT(tips(2, 1.0f)(4, 0), base(4, 0) - 0.002f);
  // Each finger's length moves that finger's tip alone.
  const std::array<int, kNumFingers> tip_joint = {16, 17, 18, 19, 20};  // thumb … pinky
  for (int f = 0; f < kNumFingers; ++f) {
    const Points s = tips(3 + f, 1.0f);
    for (int g = 0; g < kNumFingers; ++g) {
      const float moved = (s.row(tip_joint[g]) - base.row(tip_joint[g])).norm();
      if (g == f)
        EXPECT_GT(moved, 0.003f) << f;
      else
        EXPECT_LT(moved, 5e-4f) << f << " moved " << g;
    }
  }
  // Thickness widens a finger (index proximal phalanx girth) without moving its joints.
  Eigen::VectorXf b = Eigen::VectorXf::Zero(kOpenHandBetas);
  b[8] = 1.0f;
  const Points thick = shaped_vertices(m, b);
  const Points J0 = open_hand_joints({}, Eigen::VectorXf());
  const Vec3 mid = 0.5f * (J0.row(1) + J0.row(2)).transpose();
  float r0 = 0, r1 = 0;
  int n = 0;
  for (int v = 0; v < m.num_verts(); ++v) {
    if (m.weights(v, 1) < 0.7f) continue;
    if (std::abs(m.v_template(v, 0) - mid.x()) > 0.01f) continue;
    const Eigen::RowVector3f off = m.v_template.row(v) - mid.transpose();
    r0 += std::hypot(off.y(), off.z());
    const Eigen::RowVector3f off1 = thick.row(v) - mid.transpose();
    r1 += std::hypot(off1.y(), off1.z());
    ++n;
  }
  ASSERT_GT(n, 4);
  // +1σ thickness is +7 % radius on the bone; blended vertices follow in proportion.
  EXPECT_GT(r1 / r0, 1.04f);
  EXPECT_LT(r1 / r0, 1.075f);
  // Plausible extremes: ±3σ on everything keeps a finite, hand-sized mesh.
  const Points big = shaped_vertices(m, Eigen::VectorXf::Constant(kOpenHandBetas, 3.0f));
  const Points small = shaped_vertices(m, Eigen::VectorXf::Constant(kOpenHandBetas, -3.0f));
  EXPECT_TRUE(big.allFinite() && small.allFinite());
  EXPECT_LT(-big.col(0).minCoeff(), 0.26f);
  EXPECT_GT(-small.col(0).minCoeff(), 0.12f);
}

TEST(OpenHand, JointLimitsHoldTheRestPoseAndFlexTowardsThePalm) {
  const HandModel& m = hand("right");
  ASSERT_TRUE(m.has_joint_limits());
  for (int r = 0; r < 45; ++r) {
    EXPECT_LE(m.joint_limits(r, 0), 0.0f) << r;
    EXPECT_GE(m.joint_limits(r, 1), 0.0f) << r;
  }
  // Fingers (joints 1–12): flexion is +z, at least 80° at every joint, little hyperextension.
  for (int j = 1; j <= 12; ++j) {
    EXPECT_GT(m.joint_limits(3 * (j - 1) + 2, 1), 1.39f) << j;
    EXPECT_GT(m.joint_limits(3 * (j - 1) + 2, 0), -0.4f) << j;
    EXPECT_LT(m.joint_limits(3 * (j - 1) + 0, 1), 0.2f) << j;  // little twist
  }
  // Left hand: mirrored components (x kept, y and z negated and swapped).
  const HandModel& l = hand("left");
  for (int r = 0; r < 45; ++r) {
    if (r % 3 == 0) {
      EXPECT_EQ(l.joint_limits(r, 0), m.joint_limits(r, 0));
    } else {
      EXPECT_EQ(l.joint_limits(r, 0), -m.joint_limits(r, 1));
      EXPECT_EQ(l.joint_limits(r, 1), -m.joint_limits(r, 0));
    }
  }
}

TEST(OpenHand, LeftIsTheMirrorOfRight) {
  const HandModel& r = hand("right");
  const HandModel& l = hand("left");
  EXPECT_EQ(l.side, "left");
  ASSERT_EQ(l.num_verts(), r.num_verts());
  EXPECT_TRUE(l.v_template.col(0).isApprox(-r.v_template.col(0)));
  EXPECT_EQ(l.v_template.rightCols(2), r.v_template.rightCols(2));
  EXPECT_EQ(l.faces.col(0), r.faces.col(0));
  EXPECT_EQ(l.faces.col(1), r.faces.col(2));
  EXPECT_EQ(l.weights, r.weights);
  EXPECT_EQ(l.J_regressor, r.J_regressor);
  OpenHandOptions lo;
  lo.side = "left";
  std::mt19937 rng(5);
  const Eigen::VectorXf b = random_betas(rng);
  Points expect = open_hand_joints({}, b);
  expect.col(0) *= -1.0f;
  EXPECT_LT((open_hand_joints(lo, b) - expect).cwiseAbs().maxCoeff(), 1e-7f);
  EXPECT_LT((rest_skeleton(l, b).topRows(kNumSkinJoints) - expect).rowwise().norm().maxCoeff(),
            1e-3f);
  EXPECT_GT(test::signed_volume(l.v_template, l.faces), 0.0);  // still outward
}

TEST(OpenHand, ShippedAssetsAreRegeneratedByteForByte) {
  const auto tmp = std::filesystem::temp_directory_path() /
                   ("gears_open_hand_test." + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  for (const std::string side : {"right", "left"}) {
    const std::string shipped = asset("open_" + side + ".npz");
    if (!std::getenv("GEARS_UPDATE_ASSETS")) {
      ASSERT_TRUE(std::filesystem::exists(shipped)) << shipped;
    }
    OpenHandOptions o;
    o.side = side;
    const HandModel m = make_open_hand(o);  // its speed: bench/hand_bench BM_MakeOpenHand
    const std::string out = (tmp / ("open_" + side + ".npz")).string();
    m.save(out);
    if (std::getenv("GEARS_UPDATE_ASSETS")) {  // deliberate regeneration of the shipped files
      m.save(shipped);
      continue;
    }
    const std::vector<char> a = file_bytes(out), b = file_bytes(shipped);
    EXPECT_TRUE(a == b)
        << side << ": regenerated " << a.size() << " bytes differ from " << shipped << " ("
        << b.size() << " bytes); run `gears hand make --side " << side << " -o " << shipped
        << "` (or rerun this test with GEARS_UPDATE_ASSETS=1) if the generator changed on purpose";
    // The shipped file loads back to the same model.
    const HandModel back = HandModel::load(shipped);
    EXPECT_EQ(back.v_template, m.v_template);
    EXPECT_EQ(back.faces, m.faces);
    EXPECT_EQ(back.tip_vertex_ids, m.tip_vertex_ids);
  }
  std::filesystem::remove_all(tmp);
}

TEST(OpenHand, RejectsBadOptions) {
  OpenHandOptions o;
  o.side = "middle";
  EXPECT_THROW(make_open_hand(o), Error);
  o = {};
  o.target_vertices = 500;
  EXPECT_THROW(make_open_hand(o), Error);
  EXPECT_THROW(open_hand_joints({}, Eigen::VectorXf::Zero(11)), Error);
  EXPECT_THROW(open_hand_joint_axes({}, 0), Error);
}

// ---------------------------------------------------------------- posed sanity

constexpr std::array<std::array<int, 3>, kNumFingers> kFingerJoints = {
    {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}, {13, 14, 15}}};

// Deepest penetration (m) of any finger's own vertices into another finger's posed capsules.
// A vertex counts for finger f when f's joints carry ≥ 90 % of its weight (palm and web
// vertices, shared by design, are left out). The capsules lie inside the mesh, so this is a
// lower bound on true interpenetration that ignores the palm blend.
float finger_interpenetration(const HandModel& m, const PosedHand& posed, std::string* where) {
  const std::vector<OpenHandBone> bones = open_hand_bones({});
  const Points rest = m.J_regressor * m.v_template;
  float worst = 0.0f;
  for (int f = 0; f < kNumFingers; ++f) {
    for (int v = 0; v < m.num_verts(); ++v) {
      float own = 0.0f;
      for (int j : kFingerJoints[f]) own += m.weights(v, j);
      if (own < 0.9f) continue;
      const Vec3 p = posed.verts.row(v).transpose();
      for (int g = 0; g < kNumFingers; ++g) {
        if (g == f) continue;
        for (int j : kFingerJoints[g]) {
          const OpenHandBone& b = bones[j - 1];
          const Mat3 R = posed.transforms[j].topLeftCorner<3, 3>();
          const Vec3 t = posed.transforms[j].topRightCorner<3, 1>();
          const Vec3 a = R * (b.a - rest.row(j).transpose()) + t;
          const Vec3 c = R * (b.b - rest.row(j).transpose()) + t;
          const Vec3 ac = c - a;
          const float s = std::clamp((p - a).dot(ac) / ac.squaredNorm(), 0.0f, 1.0f);
          const float depth = b.ra + s * (b.rb - b.ra) - (p - (a + s * ac)).norm();
          if (depth > worst) {
            worst = depth;
            if (where)
              *where = "vertex " + std::to_string(v) + " of finger " + std::to_string(f) +
                       " in bone " + std::to_string(j);
          }
        }
      }
    }
  }
  return worst;
}

HandPose fist(const HandModel& m) {
  HandPose pose;
  for (int j = 1; j <= 12; ++j)  // fingers: 90 % of their flexion limit
    pose.theta.row(j) =
        0.9f * m.joint_limits(3 * (j - 1) + 2, 1) * open_hand_joint_axes({}, j).col(0).transpose();
  // Thumb folded under the index and middle fingers (further CMC flexion would drive it into
  // the flexed index: a real fist stops there too).
  const std::array<float, 3> thumb = {0.2f, 0.6f, 0.6f};
  for (int k = 0; k < 3; ++k)
    pose.theta.row(13 + k) = thumb[k] * open_hand_joint_axes({}, 13 + k).col(0).transpose();
  return pose;
}

TEST(OpenHand, FlatHandAndFistKeepFingersApart) {
  const HandModel& m = hand("right");
  std::string where;
  const PosedHand flat = pose_hand(m, HandPose{});
  const float flat_depth = finger_interpenetration(m, flat, &where);
  EXPECT_LT(flat_depth, 0.002f) << where;
  const PosedHand closed = pose_hand(m, fist(m));
  const float fist_depth = finger_interpenetration(m, closed, &where);
  EXPECT_LT(fist_depth, 0.002f) << where;
  // The fist is closed: every fingertip ends up near the palm (within 4 cm of the wrist–
  // knuckle midline) and below it (−y).
  for (int tip : {17, 18, 19, 20}) {
    EXPECT_LT(closed.joints(tip, 1), -0.005f) << tip;
    EXPECT_GT(closed.joints(tip, 0), -0.1f) << tip;
  }
  // Topology is the model's, and skinning keeps the surface from folding: the posed mesh
  // still bounds positive volume close to the rest volume.
  const double v0 = test::signed_volume(m.v_template, m.faces),
               v1 = test::signed_volume(closed.verts, m.faces);
  EXPECT_GT(v1, 0.8 * v0);
  EXPECT_LT(v1, 1.1 * v0);
  std::cout << "[ sanity ] interpenetration flat " << 1000 * flat_depth << " mm, fist "
            << 1000 * fist_depth << " mm; volume rest " << v0 * 1e6 << " cm³, fist " << v1 * 1e6
            << " cm³\n";
}

TEST(OpenHand, LeftFistMirrorsRightFist) {
  const HandModel& r = hand("right");
  const HandModel& l = hand("left");
  HandPose pr = fist(r), pl = pr;
  for (int j = 0; j < kNumSkinJoints; ++j) pl.theta(j, 1) *= -1, pl.theta(j, 2) *= -1;
  const PosedHand a = pose_hand(r, pr), b = pose_hand(l, pl);
  Points mirrored = a.verts;
  mirrored.col(0) *= -1.0f;
  EXPECT_LT((b.verts - mirrored).cwiseAbs().maxCoeff(), 1e-5f);
}

}  // namespace
}  // namespace gears
