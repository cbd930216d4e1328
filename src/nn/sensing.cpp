/// @file
/// @brief Sensors → tensors, and the joint-local sensing between the network's halves.
#include "gears/nn/sensing.hpp"

#include <algorithm>
#include <thread>

#include "gears/core/error.hpp"
#include "gears/hand/ik.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/sensors/cube_sensor.hpp"
#include "gears/sensors/joint_local_sensor.hpp"
#include "gears/sensors/joint_ray_sensor.hpp"
#include "gears/sensors/trajectory_features.hpp"

namespace gears {

namespace {

/// Runs f(i) for i in [0, n) on two threads (the machine's cores), in contiguous halves.
template <typename F>
void parallel_for(int n, F f) {
  const int mid = n / 2;
  std::thread worker([&] {
    for (int i = 0; i < mid; ++i) f(i);
  });
  for (int i = mid; i < n; ++i) f(i);
  worker.join();
}

}  // namespace

ObjectSurfaces make_object_surfaces(const TriangleMesh& mesh, const ModelConfig& config,
                                    uint64_t seed) {
  ObjectSurfaces s;
  s.cube = std::make_shared<const ObjectSurface>(mesh, config.cube.surface_samples, seed);
  s.local = std::make_shared<const ObjectSurface>(mesh, config.local.surface_samples, seed + 1);
  if (config.use_ray_sensor()) s.mesh = std::make_shared<const MeshQuery>(mesh);
  return s;
}

WindowInputs prepare_window(const Trajectory& wrist, const Trajectory& object,
                            const ObjectSurfaces& surfaces, int start, int T,
                            const ModelConfig& config, uint64_t seed) {
  GEARS_CHECK(wrist.size() > 0 && wrist.size() == object.size(), "wrist (", wrist.size(),
              " frames) and object (", object.size(),
              " frames) trajectories must have equal, non-zero length");
  GEARS_CHECK(T > 0 && start >= 0, "bad window: start ", start, ", length ", T);
  const CubeSensorConfig& cube_cfg = config.cube;
  const TrajectoryConfig& traj_cfg = config.trajectory;
  WindowInputs w;
  w.surfaces = surfaces;
  w.cube = torch::zeros({T, cube_cfg.num_points, kCubePointValues});
  w.trajectory = torch::zeros({T, traj_cfg.feature_dim()});
  w.cube_empty = torch::zeros({T}, torch::kBool);
  w.object_in_wrist.resize(T);
  w.wrist.resize(T);
  float* cube = w.cube.data_ptr<float>();
  float* traj = w.trajectory.data_ptr<float>();
  bool* empty = w.cube_empty.data_ptr<bool>();
  parallel_for(T, [&](int i) {
    const int t = std::min(start + i, wrist.size() - 1);
    w.wrist[i] = wrist.poses[t];
    w.object_in_wrist[i] = wrist.poses[t].inverse() * object.poses[t];
    const size_t cube_stride = static_cast<size_t>(cube_cfg.num_points) * kCubePointValues;
    const int inside =
        read_cube_sensor(*surfaces.cube, object.poses[t], wrist.poses[t], cube_cfg,
                         seed * 1000003ULL + static_cast<uint64_t>(t), cube + i * cube_stride);
    empty[i] = inside == 0;
    trajectory_features(wrist, object, *surfaces.cube, t, traj_cfg,
                        traj + static_cast<size_t>(i) * traj_cfg.feature_dim());
  });
  return w;
}

torch::Tensor joints_to_wrist_frame(const MatrixXfR& world,
                                    const std::vector<RigidTransform>& wrist) {
  const int T = static_cast<int>(wrist.size());
  GEARS_CHECK(world.rows() >= T && world.cols() == 63, "joints must be #T by 63, got ",
              world.rows(), "×", world.cols());
  torch::Tensor out = torch::empty({T, 21, 3});
  auto a = out.accessor<float, 3>();
  for (int t = 0; t < T; ++t) {
    const RigidTransform inv = wrist[t].inverse();
    for (int k = 0; k < 21; ++k) {
      const Vec3d q = inv.apply(Vec3d(world.block<1, 3>(t, 3 * k).transpose().cast<double>()));
      for (int c = 0; c < 3; ++c) a[t][k][c] = static_cast<float>(q[c]);
    }
  }
  return out;
}

MatrixXfR joints_to_world(const torch::Tensor& wrist_joints,
                          const std::vector<RigidTransform>& wrist) {
  const torch::Tensor j = wrist_joints.detach().to(torch::kCPU, torch::kFloat).contiguous();
  const int T = static_cast<int>(wrist.size());
  GEARS_CHECK(j.dim() == 3 && j.size(0) == T && j.size(1) == 21 && j.size(2) == 3,
              "joints must be [T,21,3] with T = ", T);
  auto a = j.accessor<float, 3>();
  MatrixXfR out(T, 63);
  for (int t = 0; t < T; ++t)
    for (int k = 0; k < 21; ++k) {
      const Vec3d p = wrist[t].apply(Vec3d(a[t][k][0], a[t][k][1], a[t][k][2]));
      out.block<1, 3>(t, 3 * k) = p.cast<float>().transpose();
    }
  return out;
}

torch::Tensor stack_cube(const std::vector<const WindowInputs*>& windows) {
  std::vector<torch::Tensor> parts;
  for (const WindowInputs* w : windows) parts.push_back(w->cube);
  return torch::stack(parts);
}

torch::Tensor stack_trajectory(const std::vector<const WindowInputs*>& windows) {
  std::vector<torch::Tensor> parts;
  for (const WindowInputs* w : windows) parts.push_back(w->trajectory);
  return torch::stack(parts);
}

torch::Tensor retarget_to_hands(const torch::Tensor& joints_in,
                                const std::vector<const WindowInputs*>& windows,
                                const torch::Tensor& rest_skeleton) {
  TORCH_CHECK(joints_in.dim() == 4 && joints_in.size(2) == 21 && joints_in.size(3) == 3,
              "retarget_to_hands: joints must be [B,T,21,3], got ", joints_in.sizes());
  const int64_t B = joints_in.size(0), T = joints_in.size(1);
  TORCH_CHECK(static_cast<int64_t>(windows.size()) == B, "retarget_to_hands: ", windows.size(),
              " windows for a batch of ", B);
  bool any = false;
  for (const WindowInputs* w : windows) any = any || w->rest.rows() > 0;
  if (!any) return joints_in;
  const torch::Tensor rest_t = rest_skeleton.to(torch::kCPU, torch::kFloat).contiguous();
  const Points mean_rest = Eigen::Map<const Points>(rest_t.data_ptr<float>(), 21, 3);
  torch::Tensor out = joints_in.detach().to(torch::kCPU, torch::kFloat).contiguous().clone();
  float* p = out.data_ptr<float>();
  for (int64_t b = 0; b < B; ++b) {
    if (windows[b]->rest.rows() == 0) continue;
    for (int64_t t = 0; t < T; ++t) {
      Eigen::Map<Points> j(p + (b * T + t) * 63, 21, 3);
      try {
        j = retarget_joints(Points(j), mean_rest, windows[b]->rest, static_cast<int>(t));
      } catch (const Error&) {
        // Collapsed bones early in training: no frames to turn the offsets by.
      }
    }
  }
  return out.to(joints_in.device());
}

LocalSensing sense_locally(const torch::Tensor& joints_in,
                           const std::vector<const WindowInputs*>& windows,
                           const torch::Tensor& rest_skeleton, const ModelConfig& config) {
  TORCH_CHECK(joints_in.dim() == 4 && joints_in.size(2) == 21 && joints_in.size(3) == 3,
              "sense_locally: joints must be [B,T,21,3], got ", joints_in.sizes());
  const int64_t B = joints_in.size(0), T = joints_in.size(1);
  TORCH_CHECK(static_cast<int64_t>(windows.size()) == B, "sense_locally: ", windows.size(),
              " windows for a batch of ", B);
  const torch::Device device = joints_in.device();
  const torch::Tensor joints = joints_in.detach().to(torch::kCPU, torch::kFloat).contiguous();

  const torch::Tensor rest_t = rest_skeleton.to(torch::kCPU, torch::kFloat).contiguous();
  const Points rest = Eigen::Map<const Points>(rest_t.data_ptr<float>(), 21, 3);
  const LocalSensorConfig& local_cfg = config.local;
  const bool sense_points = config.use_local_features();
  const int K = local_cfg.max_points;
  LocalSensing s;
  s.rotations = torch::empty({B, T, 21, 3, 3});
  s.origins = torch::zeros({B, T, 21, 3});
  if (sense_points) s.points = torch::zeros({B, T, 21, K, kLocalPointValues});
  float* Rp = s.rotations.data_ptr<float>();
  float* out = sense_points ? s.points.data_ptr<float>() : nullptr;
  const bool sense_rays = config.use_ray_sensor();
  const int R = config.rays.directions;
  const Points ray_dirs = sense_rays ? ray_directions(R) : Points();
  if (sense_rays) {
    for (const WindowInputs* w : windows)
      TORCH_CHECK(w->surfaces.mesh,
                  "sense_locally: the ray sensor needs the object's mesh query "
                  "(make_object_surfaces builds it when sensors.rays is on)");
    s.rays = torch::empty({B, T, 21, R});
  }
  float* ray_out = sense_rays ? s.rays.data_ptr<float>() : nullptr;
  const float* jp = joints.data_ptr<float>();
  const size_t frame_stride = static_cast<size_t>(21) * K * kLocalPointValues;
  parallel_for(static_cast<int>(B * T), [&](int bt) {
    const int b = bt / static_cast<int>(T), t = bt % static_cast<int>(T);
    const Points j = Eigen::Map<const Points>(jp + static_cast<size_t>(bt) * 63, 21, 3);
    // Eq. 3–4: the template frame of every joint. Early in training the initial joints can
    // be degenerate (collapsed bones); their frames fall back to the wrist's identity.
    std::vector<RigidTransform> frames(21);
    try {
      const IkResult ik = solve_ik(j, windows[b]->rest.rows() ? windows[b]->rest : rest, t);
      for (int k = 0; k < 21; ++k) frames[k].R = ik.frames[k].topLeftCorner<3, 3>().cast<double>();
    } catch (const Error&) {
      for (int k = 0; k < 21; ++k) frames[k].R.setIdentity();
    }
    for (int k = 0; k < 21; ++k) {
      frames[k].t = j.row(k).transpose().cast<double>();
      Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(
          Rp + (static_cast<size_t>(bt) * 21 + k) * 9) = frames[k].R.cast<float>();
    }
    if (sense_points) {
      read_joint_local_sensor(*windows[b]->surfaces.local, windows[b]->object_in_wrist[t], frames,
                              local_cfg, out + bt * frame_stride);
    }
    if (sense_rays) {
      read_joint_ray_sensor(*windows[b]->surfaces.mesh, windows[b]->object_in_wrist[t], frames,
                            ray_dirs, config.rays.max_distance,
                            ray_out + static_cast<size_t>(bt) * 21 * R);
    }
  });
  if (sense_points) s.points = s.points.to(device);
  if (sense_rays) s.rays = s.rays.to(device);
  if (config.displacement.frame_context) {
    s.cube = stack_cube(windows).narrow(1, 0, T).to(device);
    s.trajectory = stack_trajectory(windows).narrow(1, 0, T).to(device);
  }
  s.rotations = s.rotations.to(device);
  s.origins = s.origins.to(device);
  return s;
}

}  // namespace gears
