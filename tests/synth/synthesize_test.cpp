/// @file
/// @brief End-to-end synthesis on a tiny untrained model: shapes, window blending, mirror
/// symmetry of left and right hands, the out-of-reach rule, and the fitted hand.
#include "gears/synth/synthesize.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "gears/core/error.hpp"
#include "gears/core/paths.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/mirror.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/hand/ik.hpp"
#include "gears/hand/pose_hand.hpp"
#include "synth/synth_test_util.hpp"

using namespace gears;

namespace {

/// Angle (rad) between the fitted hand's global orientation and the task's wrist at frame t.
double wrist_turn(const Sequence& s, int t) {
  return geodesic_distance(axis_angle_to_matrix(s.hand_orient.row(t).transpose().cast<double>()),
                           axis_angle_to_matrix(s.wrist_orient.row(t).transpose().cast<double>()));
}

/// Σ over the hand's vertices of their squared depth (mm²) inside a ball of `radius` whose
/// centre is `centre` in the object's template frame (which only translates), mean over frames.
double ball_penetration(const Sequence& out, const Vec3& centre, float radius) {
  double sum = 0;
  for (int t = 0; t < out.num_frames(); ++t) {
    const Vec3 c = out.obj_transl.row(t).transpose() + centre;
    for (Eigen::Index v = 0; v < out.verts.cols() / 3; ++v) {
      const double depth =
          1e3 * (radius - (out.verts.block<1, 3>(t, 3 * v).transpose() - c).norm());
      if (depth > 0) sum += depth * depth;
    }
  }
  return sum / out.num_frames();
}

/// The task mirrored into a left hand's (x negated), as a left-hand clip of the same scene.
Sequence mirrored_left(Sequence task) {
  task.side = "left";
  task.wrist_pos = mirror_points(task.wrist_pos);
  task.wrist_orient = mirror_axis_angles(task.wrist_orient);
  task.obj_transl = mirror_points(task.obj_transl);
  task.obj_orient = mirror_axis_angles(task.obj_orient);
  return task;
}

}  // namespace

TEST(Synthesize, FillsEveryFrameAndFitsTheHand) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  SynthesisOptions o;
  o.fitting.adam_steps = 20;
  o.fitting.lbfgs_steps = 10;
  o.write_vertices = true;
  SynthesisTimings times;
  const Sequence out = synthesize(test::task(37), icosphere(0.04f, 3), ck, hand, o, &times);
  ASSERT_EQ(out.joints.rows(), 37);
  ASSERT_EQ(out.joints_init.rows(), 37);
  ASSERT_EQ(out.hand_pose.rows(), 37);
  ASSERT_EQ(out.verts.cols(), 3 * hand.num_verts());
  EXPECT_TRUE(out.joints.allFinite());
  EXPECT_TRUE(out.verts.allFinite());
  // The fitted hand's wrist follows the input wrist, position and orientation.
  for (int t = 0; t < 37; ++t) {
    EXPECT_LT((out.joints.block<1, 3>(t, 0) - out.wrist_pos.row(t)).norm(), 1e-5f) << t;
    EXPECT_LT(wrist_turn(out, t), 1e-5) << t;
  }
  EXPECT_GT(times.total, 0.0);
  EXPECT_NO_THROW(out.validate("synthesized"));
}

TEST(Synthesize, LeftHandIsTheMirrorOfTheRight) {
  Checkpoint ck = test::tiny_model();
  const HandModel right = load_hand_or_default("", "right");
  SynthesisOptions o;
  o.fit = false;  // compare the network outputs exactly
  const TriangleMesh sphere = icosphere(0.04f, 3);
  const Sequence r = synthesize(test::task(20), sphere, ck, right, o);
  const Sequence l = synthesize(mirrored_left(test::task(20)), mirror_mesh(sphere), ck, right, o);
  MatrixXfR back = l.joints;
  for (int c = 0; c < 63; c += 3) back.col(c) *= -1.0f;
  EXPECT_LT((back - r.joints).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(Synthesize, WithoutFittingTheTasksOwnHandIsNotPassedOn) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  // A task that carries a hand motion of its own, as a dataset clip does.
  Sequence task = test::task(12);
  const int T = task.num_frames();
  task.hand_betas = Eigen::VectorXf::Zero(hand.num_betas());
  task.hand_orient = Points::Zero(T, 3);
  task.hand_pose = MatrixXfR::Constant(T, 45, 0.2f);
  task.hand_transl = Points::Zero(T, 3);
  task.verts = MatrixXfR::Zero(T, 3 * hand.num_verts());
  SynthesisOptions o;
  o.fit = false;
  const Sequence out = synthesize(task, icosphere(0.04f, 3), ck, hand, o);
  EXPECT_FALSE(out.has_hand_pose());
  EXPECT_EQ(out.hand_orient.rows(), 0);
  EXPECT_EQ(out.hand_transl.rows(), 0);
  EXPECT_EQ(out.verts.rows(), 0);
  EXPECT_EQ(out.hand_betas.size(), hand.num_betas());  // the known shape is an input: kept
  EXPECT_EQ(out.joints.rows(), T);
  EXPECT_NO_THROW(out.validate("synthesized"));
}

TEST(Synthesize, FittingKeepsTheWristOrientationOfALeftHand) {
  Checkpoint ck = test::tiny_model();
  const HandModel right = load_hand_or_default("", "right");
  SynthesisOptions o;
  o.fitting.adam_steps = 10;
  o.fitting.lbfgs_steps = 5;
  const Sequence task = mirrored_left(test::task(12));
  const TriangleMesh sphere = mirror_mesh(icosphere(0.04f, 3));
  const Sequence held = synthesize(task, sphere, ck, right, o);
  o.fitting.hold_wrist_orientation = false;  // the paper's fit (Eq. 13) turns the hand freely
  const Sequence free = synthesize(task, sphere, ck, right, o);
  double free_turn = 0;
  for (int t = 0; t < 12; ++t) {
    EXPECT_LT(wrist_turn(held, t), 1e-5) << t;
    free_turn = std::max(free_turn, wrist_turn(free, t));
  }
  EXPECT_GT(free_turn, 1e-3);
}

TEST(Synthesize, PenetrationWeightKeepsTheHandOutOfTheObject) {
  // A ball moved onto the middle fingertip of a first synthesis, so the untrained model's hand
  // ends up inside it: with fitting's penetration term the synthesized hand goes in far less,
  // on a right task and on its mirrored left twin (whose fit runs on the mirrored scene).
  // Without the wrist held during the fit (fixed_wrist) the term pushed the hand off its wrist
  // and the shift back onto it undid that: the penetration did not drop (checked).
  Checkpoint ck = test::tiny_model();
  const HandModel right = load_hand_or_default("", "right");
  const float radius = 0.015f;
  const TriangleMesh ball = icosphere(radius, 3);
  const int T = 8;
  auto penetration = [&](const Sequence& out) {
    return ball_penetration(out, Vec3::Zero(), radius);
  };
  SynthesisOptions o;
  o.write_vertices = true;
  o.hand_betas = Eigen::VectorXf::Zero(right.num_betas());  // the untrained joints are all but
                                                            // collapsed: keep a full-size hand
  Sequence onto_finger = test::task(T);
  const Sequence first = synthesize(onto_finger, icosphere(0.04f, 3), ck, right, o);
  for (int t = 0; t < T; ++t) onto_finger.obj_transl.row(t) = first.joints.block<1, 3>(t, 3 * 18);
  for (const bool left : {false, true}) {
    const Sequence task = left ? mirrored_left(onto_finger) : onto_finger;
    const TriangleMesh mesh = left ? mirror_mesh(ball) : ball;
    o.fitting.w_penetration = 0.0f;
    const double plain = penetration(synthesize(task, mesh, ck, right, o));
    o.fitting.w_penetration = 5.0f;
    const double pushed = penetration(synthesize(task, mesh, ck, right, o));
    EXPECT_GT(plain, 1000.0) << (left ? "left" : "right");  // ~150 vertices, ~7 mm deep
    EXPECT_LT(pushed, 0.1 * plain) << (left ? "left" : "right");
  }
}

TEST(Synthesize, AGivenPenetrationFieldIsUsedAndMirroredForALeftHand) {
  // SynthesisOptions::penetration_field is the field of the task's mesh. The ball sits 2 cm off
  // its template origin, so an unmirrored field for the left twin lies 4 cm from the ball (the
  // hand then stays at 0.21 of the plain penetration: checked); mirrored, the fit pushes the
  // hand out as with the field synthesis builds itself (0.025). For the right task the given field
  // is the one synthesis would build, and the result is the same.
  Checkpoint ck = test::tiny_model();
  const HandModel right = load_hand_or_default("", "right");
  const float radius = 0.015f;
  const Vec3 centre(0.02f, 0.0f, 0.0f);
  TriangleMesh ball = icosphere(radius, 3);
  ball.vertices.rowwise() += centre.transpose();
  const int T = 8;
  SynthesisOptions o;
  o.write_vertices = true;
  o.hand_betas = Eigen::VectorXf::Zero(right.num_betas());
  Sequence onto_finger = test::task(T);
  const Sequence first = synthesize(onto_finger, icosphere(0.04f, 3), ck, right, o);
  for (int t = 0; t < T; ++t)
    onto_finger.obj_transl.row(t) = first.joints.block<1, 3>(t, 3 * 18) - centre.transpose();
  for (const bool left : {false, true}) {
    const char* side = left ? "left" : "right";
    const Sequence task = left ? mirrored_left(onto_finger) : onto_finger;
    const TriangleMesh mesh = left ? mirror_mesh(ball) : ball;
    const Vec3 c = left ? Vec3(-centre.x(), centre.y(), centre.z()) : centre;
    o.fitting.w_penetration = 0.0f;
    const double plain = ball_penetration(synthesize(task, mesh, ck, right, o), c, radius);
    o.fitting.w_penetration = 5.0f;
    const Sequence built = synthesize(task, mesh, ck, right, o);
    o.penetration_field = penetration_field(mesh);
    const Sequence given = synthesize(task, mesh, ck, right, o);
    o.penetration_field = nullptr;
    EXPECT_GT(plain, 1000.0) << side;
    EXPECT_LT(ball_penetration(built, c, radius), 0.1 * plain) << side;  // measured 0.025
    EXPECT_LT(ball_penetration(given, c, radius), 0.1 * plain) << side;  // unmirrored: 0.21
    if (!left) {
      EXPECT_LT((given.joints - built.joints).cwiseAbs().maxCoeff(), 1e-6f);
    }
  }
}

TEST(Synthesize, OutOfReachKeepsTheRelaxedHand) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  Sequence far = test::task(12);
  far.obj_transl.col(0).array() += 2.0f;  // two metres away
  SynthesisOptions o;
  o.fit = false;
  testing::internal::CaptureStderr();
  const Sequence out = synthesize(far, icosphere(0.04f, 3), ck, hand, o);
  const std::string warning = testing::internal::GetCapturedStderr();
  EXPECT_NE(warning.find("never within 25 cm of the object"), std::string::npos) << warning;
  // Every frame is the same relaxed hand relative to its wrist.
  for (int t = 1; t < 12; ++t) {
    const RigidTransform w0 =
        RigidTransform::from_axis_angle(far.wrist_orient.row(0).transpose().cast<double>(),
                                        far.wrist_pos.row(0).transpose().cast<double>());
    const RigidTransform wt =
        RigidTransform::from_axis_angle(far.wrist_orient.row(t).transpose().cast<double>(),
                                        far.wrist_pos.row(t).transpose().cast<double>());
    for (int k = 0; k < 21; ++k) {
      const Vec3d a =
          w0.inverse().apply(Vec3d(out.joints.block<1, 3>(0, 3 * k).transpose().cast<double>()));
      const Vec3d b =
          wt.inverse().apply(Vec3d(out.joints.block<1, 3>(t, 3 * k).transpose().cast<double>()));
      EXPECT_LT((a - b).norm(), 1e-5);
    }
  }
  // The initial joints hold the same relaxed hand (eval's JointInitNet row fits them).
  EXPECT_LT((out.joints_init - out.joints).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(Synthesize, HoldingTheGraspAveragesTheHeldRunInTheWristFrame) {
  // A reach, then a carry from frame 20 on: the object's pose in the wrist frame is held from
  // frame 19, so frames 20… are one run. With hold_grasp, frame t of the run is, in its wrist
  // frame, the mean of the network's joints of frames 20…t; the reach is untouched.
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  const TriangleMesh sphere = icosphere(0.04f, 3);
  const Sequence task = test::carry_task(40, 20);
  SynthesisOptions o;
  o.fit = false;
  const Sequence free = synthesize(task, sphere, ck, hand, o);
  o.hold_grasp = true;
  const Sequence held = synthesize(task, sphere, ck, hand, o);
  for (const auto member : {&Sequence::joints, &Sequence::joints_init}) {
    EXPECT_LT(((free.*member).topRows(20) - (held.*member).topRows(20)).cwiseAbs().maxCoeff(),
              1e-6f);
    for (int k : {0, 8, 20}) {
      Vec3d sum = Vec3d::Zero();
      for (int t = 20; t < 40; ++t) {
        sum += test::in_wrist_frame(task, free.*member, t, k);
        EXPECT_LT((test::in_wrist_frame(task, held.*member, t, k) - sum / (t - 19)).norm(), 1e-5)
            << "frame " << t << ", joint " << k;
      }
    }
  }
  // The carry's fingers wander less in the wrist frame: the last frame is nearer the run's
  // first than without the hold (the running mean moves by at most 1 / n of a step).
  auto drift = [&](const Sequence& s) {
    return (test::in_wrist_frame(task, s.joints, 39, 20) -
            test::in_wrist_frame(task, s.joints, 20, 20))
        .norm();
  };
  EXPECT_LT(drift(held), drift(free));
}

TEST(Synthesize, BadInputIsAClearError) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  Sequence bad = test::task(10);
  bad.wrist_pos(4, 1) = NAN;
  try {
    synthesize(bad, icosphere(0.04f, 2), ck, hand);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4"), std::string::npos) << e.what();
  }
  Sequence short_obj = test::task(10);
  short_obj.obj_transl.conservativeResize(8, 3);
  EXPECT_THROW(synthesize(short_obj, icosphere(0.04f, 2), ck, hand), Error);
}

TEST(Synthesize, AKnownHandShapeIsUsedAndHeld) {
  Checkpoint ck = test::tiny_model();
  const HandModel hand = load_hand_or_default("", "right");
  Sequence task = test::task(10);  // one window: no blending between windows
  task.hand_betas = Eigen::VectorXf::Constant(hand.num_betas(), 0.5f);
  task.hand_betas[0] = 1.5f;
  SynthesisOptions o;
  o.fitting.adam_steps = 20;
  o.fitting.lbfgs_steps = 10;
  const TriangleMesh sphere = icosphere(0.04f, 3);
  const Sequence known = synthesize(task, sphere, ck, hand, o);
  ASSERT_EQ(known.hand_betas.size(), hand.num_betas());
  EXPECT_LT((known.hand_betas - task.hand_betas).cwiseAbs().maxCoeff(), 1e-6f);

  o.ignore_task_shape = true;
  const Sequence unknown = synthesize(task, sphere, ck, hand, o);
  EXPECT_GT((unknown.hand_betas - task.hand_betas).cwiseAbs().maxCoeff(), 0.1f);
  // The initial joints are the mean-hand prediction moved onto the known hand.
  const Points rest_known = rest_skeleton(hand, task.hand_betas);
  const Points rest_mean = rest_skeleton(hand, Eigen::VectorXf::Zero(hand.num_betas()));
  float moved = 0;
  for (int t = 0; t < 10; ++t) {
    const Points k = Eigen::Map<const Points>(known.joints_init.row(t).data(), 21, 3);
    const Points u = Eigen::Map<const Points>(unknown.joints_init.row(t).data(), 21, 3);
    // Back onto the mean hand to 0.1 mm (the predicted palm is not exactly rigid, so the
    // Kabsch rotation moves a little with the shape).
    EXPECT_LT((retarget_joints(k, rest_known, rest_mean) - u).cwiseAbs().maxCoeff(), 1e-4f) << t;
    moved = std::max(moved, (k - u).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 2e-3f);

  task.hand_betas = Eigen::VectorXf::Zero(3);
  o.ignore_task_shape = false;
  try {
    synthesize(task, sphere, ck, hand, o);
    ADD_FAILURE() << "a shape of the wrong size was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hand_betas"), std::string::npos) << e.what();
  }
}

TEST(ReadTask, JsonTaskMayGiveTheHandShape) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gears_read_task." + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& betas) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << R"({"fps": 30, "obj_mesh": "m.obj", "wrist_pos": [[0, 0, 0]],)"
                        << R"( "wrist_orient": [[0, 0, 0]], "obj_transl": [[0.1, 0, 0]],)"
                        << R"( "obj_orient": [[0, 0, 0]])" << betas << "}";
    return path;
  };
  EXPECT_EQ(read_task(write("none.json", "")).hand_betas.size(), 0);
  EXPECT_EQ(read_task(write("none.json", "")).obj_mesh_unit, "m");
  EXPECT_EQ(read_task(write("cm.json", R"(, "obj_mesh_unit": "cm")")).obj_mesh_unit, "cm");
  try {
    read_task(write("ft.json", R"(, "obj_mesh_unit": "ft")"));
    ADD_FAILURE() << "an unknown mesh unit was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obj_mesh_unit"), std::string::npos) << e.what();
  }
  const Sequence s = read_task(write("shape.json", R"(, "hand_betas": [0.5, -1, 2])"));
  ASSERT_EQ(s.hand_betas.size(), 3);
  EXPECT_FLOAT_EQ(s.hand_betas[0], 0.5f);
  EXPECT_FLOAT_EQ(s.hand_betas[1], -1.0f);
  EXPECT_FLOAT_EQ(s.hand_betas[2], 2.0f);
  try {
    read_task(write("bad.json", R"(, "hand_betas": [0.5, "big"])"));
    ADD_FAILURE() << "a non-number shape value was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hand_betas"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
