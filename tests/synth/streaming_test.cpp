/// @file
/// @brief Streaming synthesis: frames one at a time give offline synthesis's joints, every
/// frame exactly once, within the stated latency.
#include "gears/synth/streaming.hpp"

#include <gtest/gtest.h>

#include "gears/core/error.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/default_hand.hpp"
#include "synth/synth_test_util.hpp"

using namespace gears;

namespace {

using test::pose_at;

/// Streams `task` frame by frame; checks the latency bound on the way.
Sequence stream(const Sequence& task, const TriangleMesh& mesh, Checkpoint& ck,
                const HandModel& hand, const SynthesisOptions& o, int lookahead = -1) {
  StreamingSynthesizer s(mesh, ck, hand, task.side, task.fps, o, lookahead);
  Sequence all;
  for (int t = 0; t < task.num_frames(); ++t) {
    append_frames(all, s.push(pose_at(task.wrist_pos, task.wrist_orient, t),
                              pose_at(task.obj_transl, task.obj_orient, t)));
    EXPECT_EQ(s.frames_out(), all.num_frames());
    EXPECT_GE(s.frames_out(), t + 1 - s.latency_frames()) << "frame " << t << " came too late";
  }
  append_frames(all, s.finish());
  EXPECT_EQ(s.frames_out(), task.num_frames());
  return all;
}

}  // namespace

TEST(Streaming, EqualsOfflineSynthesisFrameByFrame) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  const TriangleMesh sphere = icosphere(0.04f, 3);
  SynthesisOptions o;
  o.fit = false;  // fitting runs per chunk when streaming: compare the network joints
  Eigen::VectorXf shape = Eigen::VectorXf::Constant(hand.num_betas(), -0.7f);
  for (const char* side : {"right", "left"}) {
    // Shorter than a window, a tail window, several windows, and more windows (10 frames, 5
    // apart) than offline synthesis runs in one batch (kWindowsPerBatch = 32).
    for (int T : {7, 37, 64, 200}) {
      Sequence task = test::task(T);
      task.side = side;
      // A known hand shape (options for streaming, the task's key offline) on the left.
      o.hand_betas = std::string(side) == "left" ? shape : Eigen::VectorXf();
      task.hand_betas = o.hand_betas;
      const Sequence offline = synthesize(task, sphere, ck, hand, o);
      const Sequence streamed = stream(task, sphere, ck, hand, o);
      ASSERT_EQ(streamed.joints.rows(), T) << side << " T=" << T;
      EXPECT_LT((streamed.joints - offline.joints).cwiseAbs().maxCoeff(), 1e-5f)
          << side << " T=" << T;
      EXPECT_LT((streamed.joints_init - offline.joints_init).cwiseAbs().maxCoeff(), 1e-5f)
          << side << " T=" << T;
    }
  }
}

TEST(Streaming, HoldingTheGraspEqualsOfflineSynthesis) {
  // SynthesisOptions::hold_grasp's run goes on across the streamed chunks.
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  SynthesisOptions o;
  o.fit = false;
  o.hold_grasp = true;
  const Sequence task = test::carry_task(64, 20);
  const Sequence offline = synthesize(task, icosphere(0.04f, 3), ck, hand, o);
  const Sequence streamed = stream(task, icosphere(0.04f, 3), ck, hand, o);
  EXPECT_LT((streamed.joints - offline.joints).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_LT((streamed.joints_init - offline.joints_init).cwiseAbs().maxCoeff(), 1e-5f);
  o.hold_grasp = false;  // and it did something
  EXPECT_GT((synthesize(task, icosphere(0.04f, 3), ck, hand, o).joints - offline.joints)
                .cwiseAbs()
                .maxCoeff(),
            1e-4f);
}

TEST(Streaming, FitsEachChunkAndKeepsTheWristOnItsInput) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  SynthesisOptions o;
  o.fitting.adam_steps = 10;
  o.fitting.lbfgs_steps = 5;
  const Sequence task = test::task(40);
  StreamingSynthesizer s(icosphere(0.04f, 3), ck, hand, "right", 30, o);
  int rows = 0;
  auto check = [&](const Sequence& part) {
    ASSERT_EQ(part.hand_pose.rows(), part.joints.rows());
    for (Eigen::Index r = 0; r < part.joints.rows(); ++r, ++rows)
      EXPECT_LT((part.joints.block<1, 3>(r, 0) - task.wrist_pos.row(rows)).norm(), 1e-5f) << rows;
  };
  for (int t = 0; t < task.num_frames(); ++t)
    check(s.push(pose_at(task.wrist_pos, task.wrist_orient, t),
                 pose_at(task.obj_transl, task.obj_orient, t)));
  check(s.finish());
  EXPECT_EQ(rows, 40);
  EXPECT_THROW(s.push(RigidTransform{}, RigidTransform{}), Error);
}

TEST(Streaming, ALookaheadOfNoFramesAnswersAWindowSooner) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  SynthesisOptions o;
  o.fit = false;
  const Sequence task = test::task(64);
  const StreamingSynthesizer exact(icosphere(0.04f, 3), ck, hand, "right", 30, o);
  const StreamingSynthesizer soon(icosphere(0.04f, 3), ck, hand, "right", 30, o, 0);
  const StreamingSynthesizer capped(icosphere(0.04f, 3), ck, hand, "right", 30, o, 1000);
  EXPECT_EQ(exact.lookahead(), exact.trajectory_reach());
  EXPECT_EQ(soon.lookahead(), 0);
  // One window (W frames) instead of a window and the features' reach (W − 1 + reach).
  EXPECT_EQ(soon.latency_frames(), exact.latency_frames() - exact.trajectory_reach() + 1);
  EXPECT_EQ(capped.latency_frames(), exact.latency_frames());
  // stream() checks every frame against the shorter bound; the joints differ from offline
  // synthesis only where a window ran without its future.
  const Sequence offline = synthesize(task, icosphere(0.04f, 3), ck, hand, o);
  const Sequence streamed = stream(task, icosphere(0.04f, 3), ck, hand, o, 0);
  ASSERT_EQ(streamed.num_frames(), 64);
  EXPECT_GT((streamed.joints - offline.joints).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_THROW(StreamingSynthesizer(icosphere(0.04f, 3), ck, hand, "right", 30, o, -2), Error);
}

TEST(Streaming, BadFramesAreClearErrors) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  StreamingSynthesizer s(icosphere(0.04f, 3), ck, hand, "right", 30, {});
  RigidTransform bad;
  bad.R(0, 0) = 2.0;
  try {
    s.push(bad, RigidTransform{});
    FAIL() << "a non-rotation was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(StreamingSynthesizer(icosphere(0.04f, 3), ck, hand, "middle", 30, {}), Error);
}
