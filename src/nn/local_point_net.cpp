/// @file
/// @brief LocalPointNet (f_feat, §3.2) and the joint embedding g_embed (Eq. 7).
#include "gears/nn/local_point_net.hpp"

namespace gears {

LocalPointNetImpl::LocalPointNetImpl(const LocalPointNetOptions& options) : m_options(options) {
  m_mlp = register_module("mlp", PointMlp(PointMlpOptions(kInChannels, options.hidden())));
  m_out = register_module("out", torch::nn::Linear(options.hidden().back(), options.out()));
}

torch::Tensor LocalPointNetImpl::forward(const torch::Tensor& points) {
  TORCH_CHECK(points.dim() == 5 && points.size(4) == kInChannels,
              "LocalPointNet expects local points [B,T,J,K,7], got ", points.sizes());
  const std::int64_t B = points.size(0), T = points.size(1), J = points.size(2), K = points.size(3);
  const torch::Tensor flat = points.reshape({B * T * J, K, kInChannels});
  const bool fast = !is_training() && !torch::GradMode::is_enabled();
  const PointPool pool = m_options.pool();
  const torch::Tensor pooled = fast ? m_mlp->pooled_inference(flat, pool, kMaskChannel)
                                    : m_mlp->forward_pooled(flat, pool, kMaskChannel);
  return m_out(pooled).view({B, T, J, m_options.out()});
}

JointEmbeddingImpl::JointEmbeddingImpl(const JointEmbeddingOptions& options) : m_options(options) {
  m_mlp = register_module("mlp", torch::nn::Sequential());
  int c = 3;
  for (int w : options.hidden()) {
    m_mlp->push_back(torch::nn::Linear(c, w));
    m_mlp->push_back(torch::nn::ReLU());
    c = w;
  }
  m_mlp->push_back(torch::nn::Linear(c, options.out()));
}

torch::Tensor JointEmbeddingImpl::forward(const torch::Tensor& local_joints) {
  TORCH_CHECK(local_joints.size(-1) == 3, "JointEmbedding expects [...,3], got ",
              local_joints.sizes());
  return m_mlp->forward(local_joints);
}

}  // namespace gears
