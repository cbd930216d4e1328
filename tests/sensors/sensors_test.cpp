/// @file
/// @brief Sensors: outputs lie in the right frames, crops and masks behave, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/geometry/primitives.hpp"
#include "gears/sensors/cube_sensor.hpp"
#include "gears/sensors/joint_local_sensor.hpp"
#include "gears/sensors/joint_ray_sensor.hpp"
#include "gears/sensors/trajectory_features.hpp"

using namespace gears;

namespace {

/// A small sphere whose centre sits at `centre` in the object's template frame.
TriangleMesh sphere_at(const Vec3& centre, float radius) {
  TriangleMesh m = icosphere(radius, 3);
  m.vertices.rowwise() += centre.transpose();
  return m;
}

const RigidTransform kWrist{axis_angle_to_matrix(Vec3d(0.3, -0.7, 1.1)), Vec3d(0.4, -0.2, 0.9)};
const RigidTransform kObject{axis_angle_to_matrix(Vec3d(-1.0, 0.2, 0.5)), Vec3d(0.3, -0.1, 1.0)};

}  // namespace

TEST(CubeSensor, PointsComeBackInTheWristFrameInsideTheBox) {
  // Put a 1 cm sphere where the wrist frame's (−0.1, −0.08, 0.02) is.
  const Vec3d target_wrist(-0.1, -0.08, 0.02);
  const Vec3d world = kWrist.apply(target_wrist);
  const Vec3 in_object = kObject.inverse().apply(world).cast<float>();
  const ObjectSurface surface(sphere_at(in_object, 0.01f), 5000, 1);
  CubeSensorConfig cfg;
  cfg.num_points = 300;
  std::vector<float> out(cfg.num_points * kCubePointValues);
  const int inside = read_cube_sensor(surface, kObject, kWrist, cfg, 7, out.data());
  EXPECT_EQ(inside, 5000);  // the whole sphere lies in the box
  for (int k = 0; k < cfg.num_points; ++k) {
    const Eigen::Map<const Vec3> p(&out[k * 6]), n(&out[k * 6 + 3]);
    EXPECT_NEAR((p.cast<double>() - target_wrist).norm(), 0.01, 1e-3);
    EXPECT_NEAR(n.norm(), 1.0f, 1e-4);
    // Normals of a sphere point away from its centre.
    EXPECT_GT(n.dot((p.cast<double>() - target_wrist).cast<float>()), 0.0f);
  }
  // Determinism, and a different seed draws different points.
  std::vector<float> again(out.size()), other(out.size());
  read_cube_sensor(surface, kObject, kWrist, cfg, 7, again.data());
  read_cube_sensor(surface, kObject, kWrist, cfg, 8, other.data());
  EXPECT_EQ(out, again);
  EXPECT_NE(out, other);
}

TEST(CubeSensor, CropsToTheBoxAndFlagsAnEmptyCrop) {
  // A 10 cm sphere centred on the box's far corner region: only part of it is inside.
  CubeSensorConfig cfg;
  cfg.num_points = 2000;
  const Vec3d centre_wrist(0.0, 0.0, 0.0);  // wrist at the box's +x/+y face corner
  const ObjectSurface surface(
      sphere_at(kObject.inverse().apply(kWrist.apply(centre_wrist)).cast<float>(), 0.05f), 8000, 2);
  std::vector<float> out(cfg.num_points * kCubePointValues);
  const int inside = read_cube_sensor(surface, kObject, kWrist, cfg, 3, out.data());
  EXPECT_GT(inside, 8000 / 8);  // the x<0, y<0 quarter, about a quarter of the samples
  EXPECT_LT(inside, 8000 / 2);
  for (int k = 0; k < cfg.num_points; ++k) {
    EXPECT_LE(out[k * 6 + 0], 1e-6f);
    EXPECT_LE(out[k * 6 + 1], 1e-6f);
  }
  // Far away: nothing inside, all zeros.
  const RigidTransform far{kObject.R, kObject.t + Vec3d(5, 0, 0)};
  EXPECT_EQ(read_cube_sensor(surface, far, kWrist, cfg, 3, out.data()), 0);
  for (float v : out) EXPECT_EQ(v, 0.0f);
}

TEST(JointLocalSensor, KnownOffsetComesBackInTheTemplateFrame) {
  // Two joints with arbitrary template frames; a 2 mm sphere at offset d_k from each joint.
  const std::vector<RigidTransform> frames = {
      {axis_angle_to_matrix(Vec3d(0.2, 1.0, -0.4)), Vec3d(0.32, -0.05, 1.02)},
      {axis_angle_to_matrix(Vec3d(-2.0, 0.1, 0.3)), Vec3d(0.25, -0.15, 0.96)}};
  const std::vector<Vec3d> offsets = {Vec3d(0.01, 0.0, 0.005), Vec3d(-0.004, 0.012, 0.0)};
  TriangleMesh both;
  for (int k = 0; k < 2; ++k) {
    const Vec3 centre = kObject.inverse().apply(frames[k].apply(offsets[k])).cast<float>();
    const TriangleMesh s = sphere_at(centre, 0.002f);
    const int v0 = both.num_vertices();
    both.vertices.conservativeResize(v0 + s.num_vertices(), 3);
    both.vertices.bottomRows(s.num_vertices()) = s.vertices;
    const int f0 = both.num_faces();
    both.faces.conservativeResize(f0 + s.num_faces(), 3);
    both.faces.bottomRows(s.num_faces()) = s.faces.array() + v0;
  }
  const ObjectSurface surface(both, 4000, 5);
  LocalSensorConfig cfg;
  cfg.radius = 0.025;
  cfg.max_points = 4000;  // room for every sample of a sphere
  std::vector<float> out(2 * cfg.max_points * kLocalPointValues);
  const std::vector<int> counts =
      read_joint_local_sensor(surface, kObject, frames, cfg, out.data());
  for (int k = 0; k < 2; ++k) {
    // The joints are 13.6 cm apart: each sees only its own sphere, about half the samples.
    EXPECT_GT(counts[k], 1500);
    EXPECT_LT(counts[k], 2500);
    Vec3d mean = Vec3d::Zero();
    for (int i = 0; i < counts[k]; ++i) {
      const float* row = &out[(k * cfg.max_points + i) * kLocalPointValues];
      EXPECT_EQ(row[6], 1.0f);
      const Vec3d p(row[0], row[1], row[2]);
      EXPECT_NEAR((p - offsets[k]).norm(), 0.002, 2e-4);
      mean += p;
    }
    EXPECT_LT((mean / counts[k] - offsets[k]).norm(), 2e-4) << k;
  }
}

TEST(JointLocalSensor, PaddingIsMaskedAndZeroRadiusDisables) {
  const std::vector<RigidTransform> frames = {{Mat3d::Identity(), Vec3d(0, 0, 0)},
                                              {Mat3d::Identity(), Vec3d(1, 0, 0)}};
  const ObjectSurface surface(sphere_at(Vec3(0, 0, 0.03f), 0.01f), 4000, 6);
  LocalSensorConfig cfg;
  cfg.max_points = 1000;
  std::vector<float> out(2 * cfg.max_points * kLocalPointValues);
  const std::vector<int> counts =
      read_joint_local_sensor(surface, RigidTransform::identity(), frames, cfg, out.data());
  EXPECT_GT(counts[0], 0);
  EXPECT_LT(counts[0], cfg.max_points);  // only the near cap of the sphere is within r
  EXPECT_EQ(counts[1], 0);               // the second joint is far away
  for (int i = 0; i < cfg.max_points; ++i) {
    const float* row = &out[i * kLocalPointValues];
    EXPECT_EQ(row[6], i < counts[0] ? 1.0f : 0.0f);
    if (i >= counts[0]) {
      EXPECT_EQ(Eigen::Map<const Vec3>(row).norm(), 0.0f);
    }
  }
  cfg.radius = 0.0;
  EXPECT_EQ(
      read_joint_local_sensor(surface, RigidTransform::identity(), frames, cfg, out.data())[0], 0);
  for (float v : out) EXPECT_EQ(v, 0.0f);
}

TEST(TrajectoryFeatures, CanonicalisedToTheCurrentWrist) {
  // The wrist moves along world x at 0.3 m/s, turned 90° about z; the object is a sphere.
  const int T = 60;
  Points wpos(T, 3), wrot(T, 3), opos = Points::Zero(T, 3), orot = Points::Zero(T, 3);
  for (int t = 0; t < T; ++t) {
    wpos.row(t) << 0.01f * t, 0.0f, 0.0f;
    wrot.row(t) << 0.0f, 0.0f, static_cast<float>(M_PI / 2);
  }
  const Trajectory wrist = Trajectory::from_arrays(wpos, wrot, 30),
                   object = Trajectory::from_arrays(opos, orot, 30);
  const ObjectSurface surface(sphere_at(Vec3(0.3f, 0.2f, 0.0f), 0.05f), 20000, 4);
  TrajectoryConfig cfg;
  std::vector<float> f(cfg.feature_dim());
  const int t = 30;
  trajectory_features(wrist, object, surface, t, cfg, f.data());
  const Mat3d Rt = axis_angle_to_matrix(Vec3d(0, 0, M_PI / 2));
  for (int i = 0; i < cfg.samples; ++i) {
    const float* row = &f[i * TrajectoryConfig::kValuesPerSample];
    const int frame = std::clamp(t + (i - cfg.samples / 2) * cfg.step, 0, T - 1);
    const Vec3d expected_pos = Rt.transpose() * Vec3d(0.01 * (frame - t), 0, 0);
    EXPECT_NEAR((Vec3d(row[3], row[4], row[5]) - expected_pos).norm(), 0, 1e-6) << i;
    // Same orientation throughout: the 6D code of the identity.
    EXPECT_NEAR(row[6], 1.0f, 1e-6);
    EXPECT_NEAR(row[10], 1.0f, 1e-6);
    // Nearest surface point: along the line to the sphere centre, 5 cm short of it.
    const Vec3d w(0.01 * frame, 0, 0), c(0.3, 0.2, 0.0);
    const Vec3d expected_near = Rt.transpose() * ((c - w) * (1.0 - 0.05 / (c - w).norm()));
    EXPECT_NEAR((Vec3d(row[0], row[1], row[2]) - expected_near).norm(), 0, 3e-3) << i;
  }
}

TEST(JointRaySensor, DirectionsAreUnitAndSpreadOverTheSphere) {
  const Points d = ray_directions(26);
  ASSERT_EQ(d.rows(), 26);
  for (int i = 0; i < d.rows(); ++i) EXPECT_NEAR(d.row(i).norm(), 1.0f, 1e-6f);
  EXPECT_LT(d.colwise().mean().norm(), 0.05f);  // no side of the sphere favoured
  float closest = 2.0f;
  for (int i = 0; i < d.rows(); ++i)
    for (int j = i + 1; j < d.rows(); ++j)
      closest = std::min(closest, (d.row(i) - d.row(j)).norm());
  EXPECT_GT(closest, 0.4f);  // 26 even points on the unit sphere are ~0.7 apart
  EXPECT_TRUE(ray_directions(26).isApprox(d));
  EXPECT_THROW(ray_directions(0), Error);
}

TEST(JointRaySensor, ReadsTheDistanceToTheSurfaceAlongTheJointFrame) {
  // A 10 cm box (faces at ±5 cm in its template frame), posed by kObject. Joint 0 is 3 cm
  // above its top face, joint 1 inside it 3 cm below that face; each joint frame is turned
  // arbitrarily, and the rays are given in that frame.
  const MeshQuery object(box(Vec3(0.1f, 0.1f, 0.1f)));
  std::vector<RigidTransform> frames(2);
  frames[0] = {axis_angle_to_matrix(Vec3d(0.4, 1.2, -0.3)), kObject.apply(Vec3d(0, 0, 0.08))};
  frames[1] = {axis_angle_to_matrix(Vec3d(-2.0, 0.1, 0.7)), kObject.apply(Vec3d(0.01, 0, 0.02))};
  auto in_joint_frame = [&](int k, const Vec3d& object_dir) {
    return (frames[k].R.transpose() * kObject.R * object_dir).cast<float>().transpose().eval();
  };
  std::vector<float> out(6);
  for (int k = 0; k < 2; ++k) {
    Points dirs(3, 3);
    dirs.row(0) = in_joint_frame(k, Vec3d(0, 0, -1));  // down, towards the box's inside
    dirs.row(1) = in_joint_frame(k, Vec3d(0, 0, 1));   // up
    dirs.row(2) = in_joint_frame(k, Vec3d(1, 0, 0));   // sideways
    read_joint_ray_sensor(object, kObject, {frames[k]}, dirs, 0.06, out.data() + 3 * k);
  }
  EXPECT_NEAR(out[0], 0.03f / 0.06f, 1e-4f);  // meets the top face 3 cm down
  EXPECT_EQ(out[1], 1.0f);                    // nothing above within 6 cm
  EXPECT_EQ(out[2], 1.0f);                    // passes above the box
  EXPECT_EQ(out[3], 1.0f);                    // 7 cm to the bottom face: out of range
  EXPECT_NEAR(out[4], 0.03f / 0.06f, 1e-4f);  // leaves through the top face
  EXPECT_NEAR(out[5], 0.04f / 0.06f, 1e-4f);  // leaves through the side at x = 5 cm
  EXPECT_THROW(read_joint_ray_sensor(object, kObject, frames, ray_directions(3), 0.0, out.data()),
               Error);
}
