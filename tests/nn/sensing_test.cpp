/// @file
/// @brief sense_locally's joint ray sensor: the readings are the sensor's own along the frames
/// that the local sensor uses, and nothing is built or read when it is off.
#include "gears/nn/sensing.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "gears/core/rotation.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/sensors/joint_ray_sensor.hpp"
#include "reference.hpp"

using namespace gears;

TEST(SenseLocally, RayReadingsAreTheSensorAlongTheJointFrames) {
  torch::manual_seed(3);
  ModelConfig c = test::tiny_config();
  c.rays.directions = 8;
  c.rays.max_distance = 0.06;
  // A 4 cm sphere about 10 cm from a turned wrist, both still for three frames.
  const TriangleMesh mesh = icosphere(0.04f, 3);
  const ObjectSurfaces surfaces = make_object_surfaces(mesh, c, 1);
  ASSERT_TRUE(surfaces.mesh);
  Trajectory wrist, object;
  wrist.fps = object.fps = 30;
  for (int t = 0; t < 3; ++t) {
    wrist.poses.push_back({axis_angle_to_matrix(Vec3d(0.3, -0.5, 0.2)), Vec3d(0, 0, 0.1)});
    object.poses.push_back({axis_angle_to_matrix(Vec3d(0, 0.4, 0)), Vec3d(0.02, 0.01, 0)});
  }
  const WindowInputs w = prepare_window(wrist, object, surfaces, 0, 3, c, 0);
  torch::Tensor joints = torch::randn({1, 3, 21, 3}) * 0.04;  // wrist frame, joint 0 = 0
  joints.select(2, 0).zero_();
  const torch::Tensor rest = joints[0][0].clone();
  const LocalSensing s = sense_locally(joints, {&w}, rest, c);
  ASSERT_TRUE(s.rays.defined());
  ASSERT_EQ(s.rays.sizes(), (std::vector<int64_t>{1, 3, 21, 8}));
  const Points dirs = ray_directions(8);
  int hits = 0, misses = 0;
  for (int t = 0; t < 3; ++t) {
    std::vector<RigidTransform> frames(21);
    for (int k = 0; k < 21; ++k) {
      const torch::Tensor R = s.rotations[0][t][k].contiguous();
      frames[k].R =
          Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(R.data_ptr<float>())
              .cast<double>();
      for (int a = 0; a < 3; ++a) frames[k].t[a] = joints[0][t][k][a].item<float>();
    }
    std::vector<float> expected(21 * 8);
    read_joint_ray_sensor(*surfaces.mesh, w.object_in_wrist[t], frames, dirs, 0.06,
                          expected.data());
    const torch::Tensor got = s.rays[0][t].contiguous();
    for (int i = 0; i < 21 * 8; ++i) {
      EXPECT_FLOAT_EQ(got.data_ptr<float>()[i], expected[i]) << "frame " << t << " value " << i;
      (expected[i] < 1.0f ? hits : misses)++;
    }
  }
  EXPECT_GT(hits, 0);  // the scene puts the sphere within reach of some rays
  EXPECT_GT(misses, 0);

  const ModelConfig off = test::tiny_config();
  EXPECT_FALSE(make_object_surfaces(mesh, off, 1).mesh);
  EXPECT_FALSE(sense_locally(joints, {&w}, rest, off).rays.defined());
}
