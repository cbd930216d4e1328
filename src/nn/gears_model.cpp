/// @file
/// @brief GearsModel: the forward halves, the loss and device selection.
#include "gears/nn/gears_model.hpp"

#include "gears/core/error.hpp"

namespace gears {

namespace {

constexpr double kHandScale = GearsModelImpl::kHandScale;  // network units, see the header
constexpr double kDisplacementScale = GearsModelImpl::kDisplacementScale;

/// Multiplies channels [0, 3) of the last dimension by `scale` (xyz; normals and masks stay).
torch::Tensor scale_xyz(const torch::Tensor& x, double scale) {
  std::vector<double> s(static_cast<size_t>(x.size(-1)), 1.0);
  for (int c = 0; c < 3; ++c) s[c] = scale;
  return x * torch::tensor(s, x.options());
}

/// Trajectory features are samples of 12 values: nearest offset and relative position
/// (lengths), then a 6D rotation (trajectory_features.cpp).
torch::Tensor scale_trajectory(const torch::Tensor& x) {
  const std::int64_t n = TrajectoryConfig::kValuesPerSample;
  TORCH_CHECK(x.dim() == 3 && x.size(2) % n == 0, "GearsModel: trajectory features must be ",
              "[B,T,F] with F a multiple of ", n, ", got ", x.sizes());
  std::vector<double> s(static_cast<size_t>(n), 1.0);
  for (int c = 0; c < 6; ++c) s[c] = 1.0 / kHandScale;
  const torch::Tensor per_sample = torch::tensor(s, x.options());
  return (x.reshape({x.size(0), x.size(1), -1, n}) * per_sample).reshape(x.sizes());
}

}  // namespace

GearsModelImpl::GearsModelImpl(const ModelConfig& config) : m_config(config) {
  validate(config);
  const JointInitConfig& ji = config.joint_init;
  m_joint_init = register_module(
      "joint_init",
      JointInitNet(
          JointInitNetOptions()
              .encoder(ObjectEncoderOptions().hidden(ji.encoder_hidden).out(ji.object_feature))
              .trajectory_dim(config.trajectory.feature_dim())
              .head_hidden(ji.head_hidden)
              .dropout(ji.dropout)
              .num_joints(kJoints - 1)));
  if (config.displacement.enabled) {
    const LocalNetConfig& ln = config.local_net;
    // With r = 0 the local features are dropped (Table 3), so no LocalPointNet is built.
    if (config.use_local_features())
      m_local_net = register_module(
          "local_net", LocalPointNet(LocalPointNetOptions().hidden(ln.hidden).out(ln.out).pool(
                           ln.pool == "max" ? PointPool::kMaskedMax : PointPool::kMaskedMean)));
    m_embed = register_module(
        "embed", JointEmbedding(JointEmbeddingOptions().hidden(ln.embed_hidden).out(ln.embed_out)));
    const DisplacementConfig& dc = config.displacement;
    m_displacement =
        register_module("displacement", JointDisplacementNet(JointDisplacementNetOptions()
                                                                 .d_model(config.d_model())
                                                                 .heads(dc.heads)
                                                                 .ffn(dc.ffn)
                                                                 .blocks(dc.blocks)
                                                                 .dropout(dc.dropout)
                                                                 .mixer(dc.mixer)));
    if (dc.frame_context)
      m_frame_context = register_module(
          "frame_context", torch::nn::Linear(m_joint_init->context_dim(), config.d_model()));
    if (config.use_ray_sensor())
      m_ray_net = register_module(
          "ray_net",
          torch::nn::Sequential(torch::nn::Linear(config.rays.directions, 64), torch::nn::ReLU(),
                                torch::nn::Linear(64, config.d_model())));
  }
}

std::pair<torch::Tensor, torch::Tensor> GearsModelImpl::network_inputs(
    const torch::Tensor& cube_points, const torch::Tensor& trajectory) const {
  TORCH_CHECK(cube_points.dim() == 4 && cube_points.size(3) == 6,
              "GearsModel: cube points must be [B,T,N,6], got ", cube_points.sizes());
  TORCH_CHECK(trajectory.dim() == 3 && trajectory.size(0) == cube_points.size(0) &&
                  trajectory.size(1) == cube_points.size(1),
              "GearsModel: trajectory features must be [B,T,F] matching the cube points ",
              cube_points.sizes(), ", got ", trajectory.sizes());
  const std::int64_t B = cube_points.size(0), T = cube_points.size(1);
  // The cube spans ±1 in network units.
  const torch::Tensor cube = scale_xyz(cube_points, 2.0 / m_config.cube.side);
  return {cube.reshape({B * T, cube_points.size(2), 6}),
          scale_trajectory(trajectory).reshape({B * T, trajectory.size(2)})};
}

torch::Tensor GearsModelImpl::init_forward(const torch::Tensor& cube_points,
                                           const torch::Tensor& trajectory) {
  const auto [cube, traj] = network_inputs(cube_points, trajectory);
  const std::int64_t B = cube_points.size(0), T = cube_points.size(1);
  const torch::Tensor j = kHandScale * m_joint_init(cube, traj);
  const torch::Tensor wrist = torch::zeros({B * T, 1, 3}, j.options());
  return torch::cat({wrist, j}, 1).view({B, T, kJoints, 3});
}

torch::Tensor GearsModelImpl::refine_forward(const LocalSensing& sensing,
                                             const torch::Tensor& init_joints) {
  TORCH_CHECK(init_joints.dim() == 4 && init_joints.size(2) == kJoints && init_joints.size(3) == 3,
              "GearsModel: joints must be [B,T,21,3], got ", init_joints.sizes());
  if (!m_displacement) return init_joints;
  const std::int64_t B = init_joints.size(0), T = init_joints.size(1);
  // The initial joints are detached before IK (as in the authors' code): L_disp trains only
  // the displacement network.
  const torch::Tensor base = init_joints.detach();
  const torch::Tensor& R = sensing.rotations;
  TORCH_CHECK(R.defined() && R.dim() == 5 && R.size(0) == B && R.size(1) == T &&
                  R.size(2) == kJoints && R.size(3) == 3 && R.size(4) == 3,
              "GearsModel: frame rotations must be [B,T,21,3,3], got ",
              R.defined() ? R.sizes() : torch::IntArrayRef{});
  const torch::Tensor& o = sensing.origins;
  TORCH_CHECK(o.defined() && o.sizes() == base.sizes(),
              "GearsModel: frame origins must be [B,T,21,3], got ",
              o.defined() ? o.sizes() : torch::IntArrayRef{});
  // T_k⁻¹ j_k with T_k rigid: Rᵀ (j − origin), a transpose rather than an inverse (Eq. 7).
  const torch::Tensor local_joint =
      torch::matmul(R.transpose(-1, -2), (base - o).unsqueeze(-1)).squeeze(-1);
  const torch::Tensor e = m_embed(local_joint / kHandScale);  // [B,T,J,embed_out]
  torch::Tensor f;
  if (m_local_net) {
    TORCH_CHECK(sensing.points.defined() && sensing.points.dim() == 5 &&
                    sensing.points.size(0) == B && sensing.points.size(1) == T &&
                    sensing.points.size(2) == kJoints,
                "GearsModel: local points must be [B,T,21,K,7], got ",
                sensing.points.defined() ? sensing.points.sizes() : torch::IntArrayRef{});
    // The sensor ball has radius 1 in network units.
    f = m_local_net(scale_xyz(sensing.points, 1.0 / m_config.local.radius));
  } else {
    f = torch::zeros({B, T, kJoints, m_config.local_net.out}, e.options());
  }
  torch::Tensor x = torch::cat({f, e}, -1);
  if (m_frame_context) {
    TORCH_CHECK(sensing.cube.defined() && sensing.trajectory.defined() &&
                    sensing.cube.size(0) == B && sensing.cube.size(1) == T,
                "GearsModel: displacement.frame_context needs the frames' cube points and "
                "trajectory features in the sensing (sense_locally sets them)");
    // Without gradients: the JointInitNet learns from L_init alone, as without the context,
    // so its encoder needs no graph here.
    torch::Tensor context;
    {
      torch::NoGradGuard no_grad;
      const auto [cube, traj] = network_inputs(sensing.cube, sensing.trajectory);
      context = m_joint_init->context(cube, traj).view({B, T, -1});
    }
    x = x + m_frame_context(context).unsqueeze(2);
  }
  if (m_ray_net) {
    TORCH_CHECK(sensing.rays.defined() && sensing.rays.dim() == 4 && sensing.rays.size(0) == B &&
                    sensing.rays.size(1) == T && sensing.rays.size(2) == kJoints &&
                    sensing.rays.size(3) == m_config.rays.directions,
                "GearsModel: ray readings must be [B,T,21,", m_config.rays.directions, "], got ",
                sensing.rays.defined() ? sensing.rays.sizes() : torch::IntArrayRef{});
    // 1 − reading: a surface close along a ray is large, none in range is zero.
    x = x + m_ray_net->forward(1.0 - sensing.rays);
  }
  torch::Tensor d = kDisplacementScale * m_displacement(x, R);  // Eq. 11
  // The wrist is an input, not a prediction: its displacement is zero.
  torch::Tensor keep = torch::ones({kJoints, 1}, d.options());
  keep[0] = 0;
  return base + d * keep;
}

GearsOutput GearsModelImpl::forward(const torch::Tensor& cube_points,
                                    const torch::Tensor& trajectory, const LocalSensingFn& sense) {
  GearsOutput out;
  out.init = init_forward(cube_points, trajectory);
  if (!m_displacement) {
    out.refined = out.init;
    return out;
  }
  TORCH_CHECK(static_cast<bool>(sense), "GearsModel::forward needs a sensing function");
  out.refined = refine_forward(sense(out.init.detach()), out.init);
  return out;
}

GearsLoss GearsModelImpl::loss(const GearsOutput& out, const torch::Tensor& gt,
                               const torch::Tensor& gt_init_in) const {
  const torch::Tensor& gt_init = gt_init_in.defined() ? gt_init_in : gt;
  TORCH_CHECK(gt.sizes() == out.init.sizes() && gt_init.sizes() == gt.sizes(),
              "GearsModel::loss: ground truth ", gt.sizes(), " / ", gt_init.sizes(),
              " does not match the prediction ", out.init.sizes());
  // Eq. 2 and 12 over the 20 non-wrist joints, in cm²: in m² the gradients of the deeper
  // displacement layers fall to ~1e-9, where Adam's ε (1e-8) damps their steps.
  auto squared = [&](const torch::Tensor& p, const torch::Tensor& target) {
    return ((p.narrow(2, 1, kJoints - 1) - target.narrow(2, 1, kJoints - 1)) / kDisplacementScale)
        .pow(2);
  };
  GearsLoss l;
  l.init = squared(out.init, gt_init).mean();
  if (m_displacement) {
    const torch::Tensor e2 = squared(out.refined, gt);
    // train.disp_loss "distance": the per-joint distance in cm (ε keeps its gradient finite at 0).
    l.disp = m_config.train.disp_loss == "distance" ? (e2.sum(-1) + 1e-6).sqrt().mean() : e2.mean();
    l.total = m_config.train.init_weight * l.init + m_config.train.disp_weight * l.disp;
  } else {
    l.disp = l.init.detach();
    l.total = l.init;
  }
  return l;
}

torch::Device parse_device(const std::string& name) {
  GEARS_CHECK(name == "cpu" || name.rfind("cuda", 0) == 0, "unknown device '", name,
              "': use cpu or cuda (or cuda:N)");
  if (name == "cpu") return torch::kCPU;
  GEARS_CHECK(torch::cuda::is_available(), "device '", name,
              "' asked for, but this LibTorch has no CUDA device available; use --device cpu");
  try {
    return torch::Device(name);
  } catch (const c10::Error&) {
    GEARS_FAIL("bad device name '", name, "': use cpu, cuda or cuda:N");
  }
}

GearsModel make_gears_model(const ModelConfig& config) {
  GearsModel model(config);
  model->to(parse_device(config.device));
  return model;
}

}  // namespace gears
