/// @file
/// @brief ObjectEncoder and JointInitNet (paper §3.1).
#include "gears/nn/joint_init_net.hpp"

namespace gears {

ObjectEncoderImpl::ObjectEncoderImpl(const ObjectEncoderOptions& options) : m_options(options) {
  m_mlp =
      register_module("mlp", PointMlp(PointMlpOptions(options.in_channels(), options.hidden())));
  m_out = register_module("out", torch::nn::Linear(options.hidden().back(), options.out()));
}

torch::Tensor ObjectEncoderImpl::forward(const torch::Tensor& points) {
  TORCH_CHECK(points.dim() == 3 && points.size(2) == m_options.in_channels(),
              "ObjectEncoder expects cube points [B,N,", m_options.in_channels(), "], got ",
              points.sizes());
  const bool fast = !is_training() && !torch::GradMode::is_enabled();
  const torch::Tensor pooled = fast ? m_mlp->pooled_inference(points, PointPool::kMax)
                                    : m_mlp->forward_pooled(points, PointPool::kMax);
  return m_out(pooled);
}

JointInitNetImpl::JointInitNetImpl(const JointInitNetOptions& options) : m_options(options) {
  m_encoder = register_module("encoder", ObjectEncoder(options.encoder()));
  m_head = register_module("head", torch::nn::Sequential());
  int c = options.encoder().out() + options.trajectory_dim();
  for (int w : options.head_hidden()) {
    m_head->push_back(torch::nn::Linear(c, w));
    m_head->push_back(torch::nn::LayerNorm(torch::nn::LayerNormOptions({w})));
    m_head->push_back(torch::nn::ReLU());
    m_head->push_back(torch::nn::Dropout(options.dropout()));
    c = w;
  }
  torch::nn::Linear out(c, options.num_joints() * 3);
  // Outputs are in units of a hand length (GearsModel scales them to metres): start small.
  torch::NoGradGuard no_grad;
  out->weight.mul_(0.1);
  out->bias.zero_();
  m_head->push_back(out);
}

torch::Tensor JointInitNetImpl::forward(const torch::Tensor& cube_points,
                                        const torch::Tensor& trajectory) {
  const torch::Tensor out = m_head->forward(context(cube_points, trajectory));
  return out.view({-1, m_options.num_joints(), 3});
}

torch::Tensor JointInitNetImpl::context(const torch::Tensor& cube_points,
                                        const torch::Tensor& trajectory) {
  TORCH_CHECK(trajectory.dim() == 2 && trajectory.size(1) == m_options.trajectory_dim(),
              "JointInitNet expects trajectory features [B,", m_options.trajectory_dim(), "], got ",
              trajectory.sizes());
  TORCH_CHECK(cube_points.size(0) == trajectory.size(0),
              "JointInitNet: cube points and trajectory disagree on the batch: ",
              cube_points.sizes(), " vs ", trajectory.sizes());
  const torch::Tensor feature = m_encoder(cube_points);  // [B, 64]
  return torch::cat({feature, trajectory}, 1);
}

}  // namespace gears
