/// @file
/// @brief Per-sequence metrics on known configurations, frame-weighted summaries, the cube
/// descriptor and the relaxed hand.
#include "gears/eval/evaluate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/eval/baselines.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/default_hand.hpp"

using namespace gears;

namespace {

/// A closed box centred at the origin whose six faces are n×n grids of vertices (so a
/// "hand-sized box vertex set" has vertices all over its faces, not only at its corners).
TriangleMesh grid_box(const Vec3& extents, int n) {
  TriangleMesh m;
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> f;
  const Vec3 h = extents / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      const int base = static_cast<int>(v.size());
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Vec3 p;
          p[axis] = sign * h[axis];
          p[u] = -h[u] + extents[u] * i / n;
          p[w] = -h[w] + extents[w] * j / n;
          v.push_back(p);
        }
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const int a = base + i * (n + 1) + j, b = a + n + 1, c = b + 1, d = a + 1;
          // (u, w) is right-handed about +axis: counter-clockwise seen from outside for +.
          if (sign > 0)
            f.emplace_back(a, b, c), f.emplace_back(a, c, d);
          else
            f.emplace_back(a, c, b), f.emplace_back(a, d, c);
        }
    }
  m.vertices.resize(static_cast<int>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.vertices.row(static_cast<int>(i)) = v[i].transpose();
  m.faces.resize(static_cast<int>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) m.faces.row(static_cast<int>(i)) = f[i].transpose();
  return m;
}

/// An object motion of T frames: turning about z and moving along x.
Trajectory moving_object(int T) {
  Trajectory tr;
  for (int t = 0; t < T; ++t)
    tr.poses.push_back(
        RigidTransform::from_axis_angle(Vec3d(0.1 * t, 0.2, 0.3 * t), Vec3d(0.05 * t, -0.02, 0.1)));
  return tr;
}

/// The 8×8×2 cm hand box with its bottom `depth` below the top of the 10 cm object cube, in
/// the object's frame, then moved by the object's pose of each frame. joints: 21 of its
/// vertices (enough for MPJPE arithmetic).
HandMotion pushed_box(const Trajectory& object, const std::vector<double>& depths) {
  const TriangleMesh hand = grid_box(Vec3(0.08f, 0.08f, 0.02f), 10);
  const int T = static_cast<int>(depths.size());
  HandMotion m;
  m.verts.resize(T, 3 * hand.num_vertices());
  m.joints.resize(T, 63);
  for (int t = 0; t < T; ++t) {
    Points p = hand.vertices;
    p.col(2).array() += static_cast<float>(0.05 - depths[t] + 0.01);
    const Points w = object.poses[t].apply(p);
    m.verts.row(t) = Eigen::Map<const Eigen::RowVectorXf>(w.data(), w.size());
    for (int k = 0; k < 21; ++k) m.joints.block<1, 3>(t, 3 * k) = w.row(5 * k);
  }
  return m;
}

const Faces& hand_box_faces() {
  static const Faces f = grid_box(Vec3(0.08f, 0.08f, 0.02f), 10).faces;
  return f;
}

}  // namespace

TEST(EvalMetrics, BoxPushedThreeMillimetresIn) {
  EvalOptions o;
  o.voxel_pitch = 0.001;  // resolves a 3 mm slab
  const EvalObject object(grid_box(Vec3(0.1f, 0.1f, 0.1f), 4), o);
  const Trajectory motion = moving_object(3);
  const HandMotion hand = pushed_box(motion, {0.003, 0.003, 0.003});
  const SequenceMetrics m = measure_sequence(hand, hand, hand_box_faces(), object, motion, o);
  EXPECT_EQ(m.frames, 3);
  EXPECT_EQ(m.mesh_frames, 3);
  EXPECT_NEAR(m.penetration_depth, 3.0, 0.05);  // mm, the bottom face's depth
  // The overlap is an 8 × 8 × 0.3 cm slab, 19.2 cm³, voxelised at 1 mm.
  EXPECT_NEAR(m.intersection_volume, 19.2, 19.2 * 0.2);
  EXPECT_DOUBLE_EQ(m.mpjpe, 0.0);
  EXPECT_DOUBLE_EQ(m.contact_iou, 100.0);
  EXPECT_EQ(m.contact_frames, 3);
  EXPECT_DOUBLE_EQ(m.contact_ratio, 100.0);
}

TEST(EvalMetrics, FrameStepMeasuresEveryKthFrame) {
  EvalOptions o;
  const EvalObject object(grid_box(Vec3(0.1f, 0.1f, 0.1f), 4), o);
  const Trajectory motion = moving_object(4);
  const HandMotion hand = pushed_box(motion, {0.003, 0.006, 0.003, 0.006});
  const SequenceMetrics all = measure_sequence(hand, hand, hand_box_faces(), object, motion, o);
  EXPECT_EQ(all.mesh_frames, 4);
  EXPECT_NEAR(all.penetration_depth, 4.5, 0.05);
  o.frame_step = 2;
  const SequenceMetrics even = measure_sequence(hand, hand, hand_box_faces(), object, motion, o);
  EXPECT_EQ(even.mesh_frames, 2);
  EXPECT_EQ(even.frames, 4);  // MPJPE still over every frame
  EXPECT_NEAR(even.penetration_depth, 3.0, 0.05);
  o.frame_step = 0;
  EXPECT_THROW(measure_sequence(hand, hand, hand_box_faces(), object, motion, o), Error);
}

TEST(EvalMetrics, ApartFromTheObjectNothingTouches) {
  EvalOptions o;
  const EvalObject object(grid_box(Vec3(0.1f, 0.1f, 0.1f), 4), o);
  const Trajectory motion = moving_object(2);
  const HandMotion hand = pushed_box(motion, {-0.02, -0.02});  // 2 cm above the top
  const SequenceMetrics m = measure_sequence(hand, hand, hand_box_faces(), object, motion, o);
  EXPECT_DOUBLE_EQ(m.penetration_depth, 0.0);
  EXPECT_DOUBLE_EQ(m.intersection_volume, 0.0);
  EXPECT_DOUBLE_EQ(m.contact_ratio, 0.0);
  EXPECT_EQ(m.contact_frames, 0);
  EXPECT_TRUE(std::isnan(m.contact_iou));  // no ground-truth contact: undefined
}

TEST(EvalMetrics, DisjointContactsGiveZeroIoU) {
  EvalOptions o;
  const EvalObject object(grid_box(Vec3(0.1f, 0.1f, 0.1f), 4), o);
  const Trajectory motion = moving_object(2);
  const HandMotion top = pushed_box(motion, {0.001, 0.001});
  // The truth touches the bottom face instead: the same box mirrored through z = 0 (in the
  // object frame), so its contacts are 10 cm from the prediction's.
  HandMotion bottom = top;
  for (int t = 0; t < 2; ++t) {
    Points p = Eigen::Map<const Points>(top.verts.row(t).data(), top.verts.cols() / 3, 3);
    p = motion.poses[t].inverse().apply(p);
    p.col(2) *= -1.0f;
    p = motion.poses[t].apply(p);
    bottom.verts.row(t) = Eigen::Map<const Eigen::RowVectorXf>(p.data(), p.size());
  }
  const SequenceMetrics m = measure_sequence(top, bottom, hand_box_faces(), object, motion, o);
  EXPECT_EQ(m.contact_frames, 2);
  EXPECT_DOUBLE_EQ(m.contact_iou, 0.0);
  EXPECT_DOUBLE_EQ(m.contact_ratio, 100.0);  // the prediction does touch
}

TEST(EvalMetrics, JointErrorAndJitterInMillimetres) {
  EvalOptions o;
  const EvalObject object(grid_box(Vec3(0.1f, 0.1f, 0.1f), 2), o);
  const Trajectory motion = moving_object(5);
  const HandMotion truth = pushed_box(motion, {-0.05, -0.05, -0.05, -0.05, -0.05});
  HandMotion pred = truth;
  for (int t = 0; t < 5; ++t)
    for (int k = 0; k < 21; ++k) {
      pred.joints(t, 3 * k) += 0.003f;  // 3-4-5 triangle: 5 mm everywhere
      pred.joints(t, 3 * k + 1) += 0.004f;
      pred.joints(t, 3 * k + 2) += 0.001f * t * t;  // constant acceleration 2 mm/frame² in z
    }
  HandMotion still = truth;  // and the truth made static: jitter 0 by construction
  for (int t = 0; t < 5; ++t) still.joints.row(t) = truth.joints.row(0);
  const SequenceMetrics m = measure_sequence(pred, truth, hand_box_faces(), object, motion, o);
  // Per frame t the error is (3, 4, t²) mm; MPJPE is its mean norm.
  double expected = 0;
  for (int t = 0; t < 5; ++t) expected += std::sqrt(25.0 + t * t * t * t) / 5;
  EXPECT_NEAR(m.mpjpe, expected, 1e-3);
  ASSERT_EQ(m.joint_error.size(), 21u);  // every joint moved alike
  for (double e : m.joint_error) EXPECT_NEAR(e, expected, 1e-3);
  // The index tip alone 1 cm further off in frame 2: its error grows by 2 mm (1/5 frames).
  HandMotion tip = pred;
  tip.joints(2, 3 * 17 + 1) += 0.01f;
  const SequenceMetrics mt = measure_sequence(tip, truth, hand_box_faces(), object, motion, o);
  const double frame2 = std::sqrt(9.0 + 14.0 * 14.0 + 16.0) / 5 - std::sqrt(25.0 + 16.0) / 5;
  EXPECT_NEAR(mt.joint_error[17], expected + frame2, 1e-3);
  EXPECT_NEAR(mt.joint_error[16], expected, 1e-3);
  const SequenceMetrics s = measure_sequence(still, truth, hand_box_faces(), object, motion, o);
  EXPECT_NEAR(s.jitter, 0.0, 1e-9);
  // A constant z-acceleration of 2 mm/frame² on the static joints.
  HandMotion accel = still;
  for (int t = 0; t < 5; ++t)
    for (int k = 0; k < 21; ++k) accel.joints(t, 3 * k + 2) += 0.001f * t * t;
  const SequenceMetrics a = measure_sequence(accel, truth, hand_box_faces(), object, motion, o);
  EXPECT_NEAR(a.jitter, 2.0, 1e-3);
  EXPECT_EQ(a.jitter_frames, 3);
  // From grasp frame 3 on: the held frames' own MPJPE; none without a grasp frame.
  const SequenceMetrics h = measure_sequence(pred, truth, hand_box_faces(), object, motion, o, 3);
  EXPECT_EQ(h.held_frames, 2);
  EXPECT_NEAR(h.mpjpe_held, (std::sqrt(25.0 + 81.0) + std::sqrt(25.0 + 256.0)) / 2, 1e-3);
  EXPECT_NEAR(h.mpjpe, m.mpjpe, 1e-12);
  EXPECT_EQ(m.held_frames, 0);
  EXPECT_TRUE(std::isnan(m.mpjpe_held));
  // By phase: frames 0–2 are 3, 2 and 1 frames before the grasp frame (bin −10…0), 3–4 are
  // the first two held frames (bin 0…10); the other bins are empty. None without a grasp frame.
  ASSERT_EQ(h.phase_frames.size(), size_t(kPhaseBins));
  EXPECT_EQ(h.phase_frames, (std::vector<int>{0, 0, 0, 3, 2, 0, 0, 0}));
  EXPECT_NEAR(h.phase_mpjpe[4], h.mpjpe_held, 1e-9);
  EXPECT_NEAR(h.phase_mpjpe[3], (std::sqrt(25.0) + std::sqrt(26.0) + std::sqrt(41.0)) / 3, 1e-3);
  EXPECT_TRUE(std::isnan(h.phase_mpjpe[0]));
  EXPECT_TRUE(m.phase_frames.empty());
  // Shapes are checked.
  HandMotion short_pred = pred;
  short_pred.joints.conservativeResize(4, 63);
  EXPECT_THROW(measure_sequence(short_pred, truth, hand_box_faces(), object, motion, o), Error);
}

TEST(EvalSummary, PhaseBinsFromTheGraspFrame) {
  // Bins of 10 frames from the grasp frame; the first and last open-ended.
  EXPECT_EQ(phase_bin_of(-1000), 0);
  EXPECT_EQ(phase_bin_of(-31), 0);
  EXPECT_EQ(phase_bin_of(-30), 1);
  EXPECT_EQ(phase_bin_of(-11), 2);
  EXPECT_EQ(phase_bin_of(-10), 3);
  EXPECT_EQ(phase_bin_of(-1), 3);
  EXPECT_EQ(phase_bin_of(0), 4);
  EXPECT_EQ(phase_bin_of(9), 4);
  EXPECT_EQ(phase_bin_of(10), 5);
  EXPECT_EQ(phase_bin_of(29), 6);
  EXPECT_EQ(phase_bin_of(30), 7);
  EXPECT_EQ(phase_bin_of(1000), 7);
  for (int k = 1; k < kPhaseBins; ++k) EXPECT_EQ(phase_bin_of(phase_bin_start(k)), k);
}

TEST(EvalSummary, FrameWeightedMeans) {
  const double nan_ = std::numeric_limits<double>::quiet_NaN();
  SequenceMetrics a, b, c;
  a.frames = 10, a.jitter_frames = 8, a.mesh_frames = 5, a.contact_frames = 4;
  a.mpjpe = 1, a.jitter = 2, a.penetration_depth = 3, a.intersection_volume = 1, a.contact_iou = 50,
  a.contact_ratio = 80;
  b.frames = 30, b.jitter_frames = 28, b.mesh_frames = 15, b.contact_frames = 0;
  b.mpjpe = 5, b.jitter = 4, b.penetration_depth = 1, b.intersection_volume = 3,
  b.contact_iou = std::numeric_limits<double>::quiet_NaN(), b.contact_ratio = 0;
  c.frames = 20, c.jitter_frames = 18, c.mesh_frames = 10, c.contact_frames = 6;
  c.mpjpe = 2, c.jitter = 1, c.penetration_depth = 0, c.intersection_volume = 0,
  c.contact_iou = 100, c.contact_ratio = 60;
  a.held_frames = 4, a.mpjpe_held = 0.5;  // c has none: it does not count
  b.held_frames = 12, b.mpjpe_held = 4.5;
  // Phase bins: a and b have them (b's first bin empty), c not: pooled over a and b by frames.
  a.phase_frames = {2, 8, 0, 0, 0, 0, 0, 0},
  a.phase_mpjpe = {1, 3, nan_, nan_, nan_, nan_, nan_, nan_};
  b.phase_frames = {0, 2, 0, 0, 0, 0, 0, 28},
  b.phase_mpjpe = {nan_, 6, nan_, nan_, nan_, nan_, nan_, 5};
  const MetricSummary s = summarize({a, b, c}, "m", "mug");
  EXPECT_EQ(s.phase_frames, (std::vector<int>{2, 10, 0, 0, 0, 0, 0, 28}));
  EXPECT_NEAR(s.phase_mpjpe[0], 1, 1e-12);
  EXPECT_NEAR(s.phase_mpjpe[1], (8 * 3 + 2 * 6) / 10.0, 1e-12);
  EXPECT_TRUE(std::isnan(s.phase_mpjpe[2]));
  EXPECT_NEAR(s.phase_mpjpe[7], 5, 1e-12);
  EXPECT_TRUE(summarize({c}, "m").phase_frames.empty());
  EXPECT_EQ(s.held_frames, 16);
  EXPECT_NEAR(s.mpjpe_held, (4 * 0.5 + 12 * 4.5) / 16, 1e-12);
  EXPECT_EQ(s.method, "m");
  EXPECT_EQ(s.object, "mug");
  EXPECT_EQ(s.sequences, 3);
  EXPECT_EQ(s.frames, 60);
  EXPECT_NEAR(s.mpjpe, (10 * 1 + 30 * 5 + 20 * 2) / 60.0, 1e-12);
  EXPECT_NEAR(s.jitter, (8 * 2 + 28 * 4 + 18 * 1) / 54.0, 1e-12);
  EXPECT_NEAR(s.penetration_depth, (5 * 3 + 15 * 1 + 0) / 30.0, 1e-12);
  EXPECT_NEAR(s.intersection_volume, (5 * 1 + 15 * 3) / 30.0, 1e-12);
  EXPECT_NEAR(s.contact_ratio, (5 * 80 + 0 + 10 * 60) / 30.0, 1e-12);
  // The sequence without ground-truth contact does not enter C-IoU (its NaN neither).
  EXPECT_NEAR(s.contact_iou, (4 * 50 + 6 * 100) / 10.0, 1e-12);
  EXPECT_TRUE(std::isnan(summarize({b}, "m").contact_iou));
  EXPECT_TRUE(std::isnan(summarize({}, "m").mpjpe));
  EXPECT_TRUE(s.joint_error.empty());  // none of the rows has per-joint errors
  a.joint_error.assign(21, 1.0), b.joint_error.assign(21, 5.0), c.joint_error.assign(21, 2.0);
  b.joint_error[20] = 11.0;
  const MetricSummary j = summarize({a, b, c}, "m");
  ASSERT_EQ(j.joint_error.size(), 21u);
  EXPECT_NEAR(j.joint_error[0], (10 * 1 + 30 * 5 + 20 * 2) / 60.0, 1e-12);
  EXPECT_NEAR(j.joint_error[20], (10 * 1 + 30 * 11 + 20 * 2) / 60.0, 1e-12);
}

TEST(EvalBaselines, CubeDescriptorHoldsTheAreaInsideTheBox) {
  const TriangleMesh cube = box(Vec3(0.04f, 0.04f, 0.04f));  // 96 cm² of surface
  const ObjectSurface surface(cube, 5000, 3);
  const double per_sample = cube.total_area() / surface.size();
  CubeSensorConfig cfg;  // 24 cm box centred at (−12, −12, 0) cm in the wrist frame
  const RigidTransform wrist =
      RigidTransform::from_axis_angle(Vec3d(0.3, -0.2, 1.0), Vec3d(0.5, 0.1, 0.2));
  // The object at the box centre: wholly inside.
  const RigidTransform inside{wrist.R * axis_angle_to_matrix(Vec3d(0.2, 0.1, 0)),
                              wrist.apply(Vec3d(-0.12, -0.12, 0.0))};
  const Eigen::VectorXf d = cube_descriptor(surface.points(), per_sample, inside, wrist, cfg, 6);
  ASSERT_EQ(d.size(), 216);
  EXPECT_NEAR(d.sum(), 96.0, 1e-2);
  EXPECT_GT((d.array() > 0).count(), 1);  // spread over cells, not one bin
  // Half outside: the box face x = 0 cuts the object in two.
  const RigidTransform half{wrist.R, wrist.apply(Vec3d(0.0, -0.12, 0.0))};
  EXPECT_NEAR(cube_descriptor(surface.points(), per_sample, half, wrist, cfg, 6).sum(), 48.0, 2.0);
  // Far away: nothing.
  const RigidTransform far{wrist.R, wrist.apply(Vec3d(1.0, 0.0, 0.0))};
  EXPECT_EQ(cube_descriptor(surface.points(), per_sample, far, wrist, cfg, 6).sum(), 0.0f);
}

TEST(EvalBaselines, RelaxedHandSitsOnTheWrist) {
  const HandModel hand = load_hand_or_default("", "right");
  Sequence task;
  const int T = 4;
  task.obj_transl = Points::Zero(T, 3);
  task.obj_orient = Points::Zero(T, 3);
  task.wrist_pos.resize(T, 3);
  task.wrist_orient.resize(T, 3);
  for (int t = 0; t < T; ++t) {
    task.wrist_pos.row(t) << 0.1f * t, 0.02f, -0.3f;
    task.wrist_orient.row(t) << 0.5f * t, 0.1f, -0.2f;
  }
  const HandMotion m = relaxed_hand_motion(hand, task);
  ASSERT_EQ(m.verts.cols(), 3 * hand.num_verts());
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((m.joints.block<1, 3>(t, 0) - task.wrist_pos.row(t)).norm(), 1e-5f);
    // The same hand in every wrist frame: the joints move rigidly with the wrist.
    const RigidTransform w0 =
        RigidTransform::from_axis_angle(task.wrist_orient.row(0).transpose().cast<double>(),
                                        task.wrist_pos.row(0).transpose().cast<double>());
    const RigidTransform wt =
        RigidTransform::from_axis_angle(task.wrist_orient.row(t).transpose().cast<double>(),
                                        task.wrist_pos.row(t).transpose().cast<double>());
    for (int k = 0; k < 21; ++k) {
      const Vec3d a =
          w0.inverse().apply(Vec3d(m.joints.block<1, 3>(0, 3 * k).transpose().cast<double>()));
      const Vec3d b =
          wt.inverse().apply(Vec3d(m.joints.block<1, 3>(t, 3 * k).transpose().cast<double>()));
      EXPECT_LT((a - b).norm(), 1e-5);
    }
  }
  // With the task's hand shape known, the relaxed hand is that hand: same wrist, its palm.
  task.hand_betas = Eigen::VectorXf::Zero(hand.num_betas());
  task.hand_betas[0] = 2.0f;
  const HandMotion big = relaxed_hand_motion(hand, task);
  const Points rest = rest_skeleton(hand, task.hand_betas);
  for (int t = 0; t < T; ++t) {
    EXPECT_LT((big.joints.block<1, 3>(t, 0) - task.wrist_pos.row(t)).norm(), 1e-5f);
    const float knuckle = (big.joints.block<1, 3>(t, 3 * 4) - big.joints.block<1, 3>(t, 0)).norm();
    EXPECT_NEAR(knuckle, (rest.row(4) - rest.row(0)).norm(), 1e-5f);  // the middle knuckle
    EXPECT_GT(knuckle, (m.joints.block<1, 3>(t, 3 * 4) - m.joints.block<1, 3>(t, 0)).norm());
  }
}
