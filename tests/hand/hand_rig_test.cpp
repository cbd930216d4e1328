/// @file
/// @brief The hand as a skinned rig: its skinning reproduces pose_hand (exactly without pose
/// blend shapes and with at most four joints per vertex; within a millimetre on the open hand),
/// on both sides, and names what it lacks.
#include "gears/hand/hand_rig.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/gltf_export.hpp"
#include "gears/io/sequence_io.hpp"
#include "test_hand.hpp"

namespace gears {
namespace {

/// T frames of a hand closing from flat to a grasp-like bend (about 1 rad on the flexion
/// axes), turning and moving, with a shape.
Sequence closing_hand(int T, int num_betas, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 0.25f);
  Sequence s;
  s.fps = 30;
  s.hand_betas = Eigen::VectorXf::Constant(num_betas, 0.5f);
  s.hand_orient.resize(T, 3);
  s.hand_pose.resize(T, 45);
  s.hand_transl.resize(T, 3);
  Eigen::VectorXf bend(45);
  for (int i = 0; i < 45; ++i) bend[i] = n(rng) + (i % 3 == 2 ? 1.0f : 0.0f);
  for (int t = 0; t < T; ++t) {
    const float a = static_cast<float>(t) / static_cast<float>(T - 1);
    s.hand_orient.row(t) << 0.3f * a, -0.5f * a, 1.0f + a;
    s.hand_pose.row(t) = a * bend.transpose();
    s.hand_transl.row(t) << 0.1f * a, 0.2f, -0.05f * a;
  }
  return s;
}

/// The rig's distance to the hand model's own vertices over the sequence.
float deviation(const SkinnedHandTrack& rig, const HandModel& m, const Sequence& s) {
  return rig_deviation(
      rig, pose_hand_motion(m, s.hand_betas, s.hand_orient, s.hand_pose, s.hand_transl).verts);
}

int max_influences(const HandModel& m) {
  int most = 0;
  for (Eigen::Index v = 0; v < m.weights.rows(); ++v)
    most = std::max(most, static_cast<int>((m.weights.row(v).array() > 0.0f).count()));
  return most;
}

TEST(HandRig, SkinsAsPoseHandWithoutPoseBlendShapes) {
  HandModel m = test::make_test_hand();
  m.posedirs.setZero();
  // Four joints at most per vertex, so that the rig's weights are the model's.
  for (Eigen::Index v = 0; v < m.weights.rows(); ++v) {
    Eigen::RowVectorXf w = m.weights.row(v);
    for (int extra = static_cast<int>((w.array() > 0.0f).count()); extra > 4; --extra) {
      Eigen::Index smallest = 0;
      float s = 2.0f;
      for (Eigen::Index j = 0; j < w.size(); ++j)
        if (w[j] > 0.0f && w[j] < s) s = w[j], smallest = j;
      w[smallest] = 0.0f;
    }
    m.weights.row(v) = w / w.sum();
  }
  const Sequence s = closing_hand(8, m.num_betas(), 1);
  const SkinnedHandTrack rig = hand_rig(m, s, "hand");
  EXPECT_EQ(rig.rest_joints.rows(), kNumSkinJoints);
  EXPECT_EQ(rig.joint_names[4], std::string(kJointNames[4]));
  EXPECT_LT(deviation(rig, m, s), 2e-6f);  // float rounding only
  // The pose matters: the last frame is far from the first.
  EXPECT_GT((rig.skin(7) - rig.skin(0)).rowwise().norm().maxCoeff(), 0.05f);
}

TEST(HandRig, TheOpenHandWithinAMillimetre) {
  for (const std::string side : {"right", "left"}) {
    const HandModel m = load_hand_or_default("", side);
    ASSERT_GT(max_influences(m), 4) << "the open hand's weights were cut to four: update this test";
    const Sequence s = closing_hand(12, m.num_betas(), 2);
    const SkinnedHandTrack rig = hand_rig(m, s, side);
    // Four joints per vertex where the model has up to seven: the worst vertex of the worst
    // frame is 0.62 mm off on this bend of about 1 rad per joint (0.73 mm with the model's
    // four largest weights renormalised, before the refit).
    const float d = deviation(rig, m, s);
    EXPECT_LT(d, 1e-3f) << side;
    EXPECT_GT(d, 0.0f) << side;  // it is an approximation, and the measure sees it
    for (Eigen::Index v = 0; v < rig.joint_weights.rows(); ++v)
      EXPECT_NEAR(rig.joint_weights.row(v).sum(), 1.0f, 1e-6f);
  }
}

TEST(HandRig, PoseBlendShapesAreWhatItLacks) {
  HandModel m = test::make_test_hand();
  const Sequence s = closing_hand(6, m.num_betas(), 3);
  const float with = deviation(hand_rig(m, s, "hand"), m, s);
  m.posedirs.setZero();
  const float without = deviation(hand_rig(m, s, "hand"), m, s);
  EXPECT_GT(with, 2.0f * without + 1e-5f);
}

TEST(HandRig, NeedsTheHandsParameters) {
  Sequence s;
  s.verts = MatrixXfR::Zero(3, 30);
  try {
    hand_rig(test::make_test_hand(), s, "hand");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no hand pose"), std::string::npos) << e.what();
  }
}

/// The rig's weights as plain truncation would have them: each vertex's four largest of the
/// model's, renormalised (the joints are the same four the rig keeps).
SkinnedHandTrack truncated(SkinnedHandTrack rig, const HandModel& m) {
  for (Eigen::Index v = 0; v < rig.joint_weights.rows(); ++v) {
    std::vector<std::pair<float, int>> w;
    for (int j = 0; j < kNumSkinJoints; ++j) w.emplace_back(m.weights(v, j), j);
    std::sort(w.begin(), w.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    float sum = 0.0f;
    for (int i = 0; i < 4; ++i) sum += w[size_t(i)].first;
    for (int i = 0; i < 4; ++i) {
      rig.joint_ids(v, i) = w[size_t(i)].first > 0.0f ? w[size_t(i)].second : 0;
      rig.joint_weights(v, i) = w[size_t(i)].first / sum;
    }
  }
  return rig;
}

/// The mean distance (m) over frames and vertices between the rig and the model's hand.
double mean_deviation(const SkinnedHandTrack& rig, const HandModel& m, const Sequence& s) {
  const MatrixXfR verts =
      pose_hand_motion(m, s.hand_betas, s.hand_orient, s.hand_pose, s.hand_transl).verts;
  const auto V = rig.rest_vertices.rows();
  double sum = 0.0;
  for (int t = 0; t < rig.num_frames(); ++t)
    sum +=
        (rig.skin(t) - Eigen::Map<const Points>(verts.row(t).data(), V, 3)).rowwise().norm().sum();
  return sum / static_cast<double>(rig.num_frames() * V);
}

TEST(HandRig, RefitWeightsBeatTruncation) {
  for (const std::string side : {"right", "left"}) {
    const HandModel m = load_hand_or_default("", side);
    const Sequence clip = closing_hand(12, m.num_betas(), 2);
    const SkinnedHandTrack rig = hand_rig(m, clip, side);
    for (Eigen::Index v = 0; v < rig.joint_weights.rows(); ++v) {
      EXPECT_NEAR(rig.joint_weights.row(v).sum(), 1.0f, 1e-6f);
      EXPECT_GE(rig.joint_weights.row(v).minCoeff(), 0.0f);
    }
    // On the clip the weights were fitted to (measured: worst 0.62 against 0.73 mm, mean
    // 3.3 against 5.0 µm) and on poses they never saw, the rig posed by another clip as an
    // animator would (0.64–0.66 against 0.89–0.91 mm, mean 3.9–4.4 against 5.9–6.0 µm).
    Sequence other = closing_hand(12, m.num_betas(), 9);
    SkinnedHandTrack reposed = rig;
    reposed.rotations.leftCols(3) = other.hand_orient;
    reposed.rotations.rightCols(45) = other.hand_pose;
    reposed.translation = other.hand_transl;
    EXPECT_LT(deviation(rig, m, clip), 0.9f * deviation(truncated(rig, m), m, clip)) << side;
    EXPECT_LT(deviation(reposed, m, other), 0.8f * deviation(truncated(reposed, m), m, other))
        << side;
    EXPECT_LT(mean_deviation(rig, m, clip), 0.8 * mean_deviation(truncated(rig, m), m, clip));
    EXPECT_LT(mean_deviation(reposed, m, other),
              0.8 * mean_deviation(truncated(reposed, m), m, other));
  }
}

/// `seq`'s hand as gears export --rig writes it, beside a box that stays put; `record_side`
/// false leaves the side out, as a tool that drops gears' records does.
void write_rig_glb(const HandModel& m, const Sequence& seq, const std::string& path,
                   bool record_side = true) {
  AnimatedScene scene;
  RigidMeshTrack box;
  box.name = "box";
  box.vertices = Points::Random(8, 3) * 0.05f;
  box.faces.resize(1, 3);
  box.faces << 0, 1, 2;
  box.poses.assign(size_t(seq.hand_pose.rows()), RigidTransform::identity());
  scene.objects.push_back(box);
  scene.rigs.push_back(hand_rig(m, seq, "clip"));
  if (!record_side) scene.rigs.back().side.clear();
  write_glb(scene, path);
}

double angle_between(const Vec3& a, const Vec3& b) {
  return geodesic_distance(axis_angle_to_matrix(a.cast<double>()),
                           axis_angle_to_matrix(b.cast<double>()));
}

/// A closing hand of `side` (T frames, a shape of 0.5) exported as a rig to the temp folder.
struct RigFile {
  Sequence clip;
  std::string path;
};
RigFile rig_file(const std::string& side, int T, unsigned seed, const std::string& stem,
                 bool record_side = true) {
  const HandModel m = load_hand_or_default("", side);
  RigFile f{closing_hand(T, m.num_betas(), seed),
            ::testing::TempDir() + "/" + stem + side + ".glb"};
  f.clip.side = side;
  write_rig_glb(m, f.clip, f.path, record_side);
  return f;
}

/// The wrist's orientation of every frame of `task` against the clip's hand.
void expect_wrist_orientation(const Sequence& task, const Sequence& clip) {
  ASSERT_EQ(task.num_frames(), clip.hand_orient.rows());
  for (int t = 0; t < task.num_frames(); ++t)
    EXPECT_LT(angle_between(task.wrist_orient.row(t), clip.hand_orient.row(t)), 1e-5) << t;
}

TEST(HandRig, ATaskFromItsGltfHasTheWristAndTheShape) {
  for (const std::string side : {"right", "left"}) {
    const RigFile f = rig_file(side, 10, 5, "rig_task_");
    const Sequence task = task_from_gltf(f.path);
    EXPECT_EQ(task.side, side);
    EXPECT_EQ(task.hand_betas, f.clip.hand_betas);  // recorded, so the palm fit has the shape
    expect_wrist_orientation(task, f.clip);
    const Points rest = rest_skeleton(load_hand_or_default("", side), f.clip.hand_betas);
    for (int t = 0; t < 10; ++t)
      EXPECT_LT((task.wrist_pos.row(t) - rest.row(0) - f.clip.hand_transl.row(t)).norm(), 1e-6f);
  }
}

TEST(HandRig, ATaskFromARigWithoutItsSideTakesTheSideItsKnucklesFit) {
  for (const std::string side : {"right", "left"}) {
    const RigFile f = rig_file(side, 6, 6, "rig_noside_", /*record_side=*/false);
    EXPECT_FALSE(read_gltf_task(f.path).side_known);
    const Sequence task = task_from_gltf(f.path);
    EXPECT_EQ(task.side, side);
    expect_wrist_orientation(task, f.clip);
    GltfTaskOptions wrong;
    wrong.side = side == "right" ? "left" : "right";
    EXPECT_EQ(task_from_gltf(f.path, wrong).side, wrong.side);  // --side is obeyed
  }
}

TEST(HandRig, ATaskFromBlendersReexportOfARigKeepsTheWrist) {
  // tests/hand/data: a 6-frame synthesized grasp exported with --rig, imported in Blender 3.4,
  // moved 3 cm along x and exported again (tools/blender/reexport.py). Blender re-oriented the
  // bones and dropped the extras (the side and the shape).
  const std::string dir = std::string(GEARS_SOURCE_DIR) + "/tests/hand/data/";
  const Sequence source = read_sequence(dir + "blender_reexport_source.npz");
  const Sequence task = task_from_gltf(dir + "blender_reexport.glb");
  const GltfTask raw = read_gltf_task(dir + "blender_reexport.glb");
  ASSERT_EQ(task.num_frames(), source.num_frames());
  EXPECT_EQ(task.hand_betas.size(), 0);
  const Vec3 moved(0.03f, 0.0f, 0.0f);
  for (int t = 0; t < task.num_frames(); ++t) {
    EXPECT_LT(
        (task.wrist_pos.row(t).transpose() - source.wrist_pos.row(t).transpose() - moved).norm(),
        1e-5f)
        << t;
    EXPECT_LT(
        (task.obj_transl.row(t).transpose() - source.obj_transl.row(t).transpose() - moved).norm(),
        1e-5f)
        << t;
    // The palm fit with the mean shape (the source's is not: betas 1, −0.5, 0.3): measured
    // 0.08°. The wrist node's own frame is a quarter turn off, Blender's bone axes.
    EXPECT_LT(angle_between(task.wrist_orient.row(t), source.wrist_orient.row(t)), 0.005) << t;
    EXPECT_GT(angle_between(raw.task.wrist_orient.row(t), source.wrist_orient.row(t)), 1.0) << t;
  }
  EXPECT_EQ(task.obj_verts.rows(), 8);
}

}  // namespace
}  // namespace gears
