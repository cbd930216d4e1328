/// @file
/// @brief A straightforward reference forward of the GEARS networks in plain torch ops, reading
/// the weights of a built model by parameter name, plus shared test helpers.
#pragma once

#include <torch/torch.h>

#include <cmath>
#include <string>

#include "gears/nn/gears_model.hpp"

namespace gears::test {

using Params = torch::OrderedDict<std::string, torch::Tensor>;

inline torch::Tensor lin(const torch::Tensor& x, const Params& p, const std::string& name) {
  return torch::matmul(x, p[name + ".weight"].t()) + p[name + ".bias"];
}

inline torch::Tensor ln(const torch::Tensor& x, const Params& p, const std::string& name) {
  const torch::Tensor mean = x.mean(-1, true);
  const torch::Tensor var = (x - mean).pow(2).mean(-1, true);
  return (x - mean) / torch::sqrt(var + 1e-5) * p[name + ".weight"] + p[name + ".bias"];
}

inline torch::Tensor point_mlp(torch::Tensor x, const Params& p, const std::string& prefix,
                               std::size_t layers) {
  for (std::size_t i = 0; i < layers; ++i)
    x = torch::relu(ln(lin(x, p, prefix + ".linears." + std::to_string(i)), p,
                       prefix + ".norms." + std::to_string(i)));
  return x;
}

/// The JointInitNet module alone: cube [B,T,N,6], traj [B,T,F] → [B,T,20,3], in the units
/// it is given.
inline torch::Tensor ref_joint_init_net(const ModelConfig& c, const Params& p,
                                        const torch::Tensor& cube, const torch::Tensor& traj) {
  const torch::Tensor h =
      point_mlp(cube, p, "joint_init.encoder.mlp", c.joint_init.encoder_hidden.size());
  const torch::Tensor feat = lin(std::get<0>(h.max(2)), p, "joint_init.encoder.out");
  torch::Tensor x = torch::cat({feat, traj}, -1);
  std::size_t idx = 0;
  for (std::size_t i = 0; i < c.joint_init.head_hidden.size(); ++i, idx += 4)
    x = torch::relu(ln(lin(x, p, "joint_init.head." + std::to_string(idx)), p,
                       "joint_init.head." + std::to_string(idx + 1)));
  x = lin(x, p, "joint_init.head." + std::to_string(idx));
  return x.view({cube.size(0), cube.size(1), 20, 3});
}

/// GearsModel's first half: cube [B,T,N,6], traj [B,T,F] (metres) → [B,T,21,3] (metres).
inline torch::Tensor ref_init(const ModelConfig& c, const Params& p, const torch::Tensor& cube,
                              const torch::Tensor& traj) {
  // Network units (GearsModelImpl::kHandScale): cube xyz over half the side, trajectory
  // lengths (the first 6 of every 12 values) over the hand scale, joints back to metres.
  const double hand = GearsModelImpl::kHandScale;
  const torch::Tensor xyz = cube.narrow(-1, 0, 3) * (2.0 / c.cube.side);
  const torch::Tensor cube_n = torch::cat({xyz, cube.narrow(-1, 3, 3)}, -1);
  const auto F = traj.size(-1);
  const torch::Tensor ts = traj.reshape({traj.size(0), traj.size(1), F / 12, 12});
  const torch::Tensor traj_n =
      torch::cat({ts.narrow(-1, 0, 6) / hand, ts.narrow(-1, 6, 6)}, -1).reshape(traj.sizes());
  const torch::Tensor x = hand * ref_joint_init_net(c, p, cube_n, traj_n);
  return torch::cat({torch::zeros({cube.size(0), cube.size(1), 1, 3}), x}, 2);
}

/// points [B,T,J,K,7] → [B,T,J,out]; masked mean written as an explicit masked sum.
inline torch::Tensor ref_local(const ModelConfig& c, const Params& p, const torch::Tensor& pts) {
  const torch::Tensor h = point_mlp(pts, p, "local_net.mlp", c.local_net.hidden.size());
  const torch::Tensor m = (pts.select(-1, 6) > 0.5).to(torch::kFloat);
  const torch::Tensor mean = (h * m.unsqueeze(-1)).sum(-2) / m.sum(-1, true).clamp_min(1.0);
  return lin(mean, p, "local_net.out");
}

inline torch::Tensor ref_attention(const torch::Tensor& x, const Params& p,
                                   const std::string& prefix, int heads) {
  const auto S = x.size(0), L = x.size(1), d = x.size(2), dh = d / heads;
  auto qkv = lin(x, p, prefix + ".qkv").chunk(3, -1);
  auto split = [&](const torch::Tensor& t) { return t.reshape({S, L, heads, dh}).transpose(1, 2); };
  const torch::Tensor q = split(qkv[0]), k = split(qkv[1]), v = split(qkv[2]);
  const torch::Tensor a =
      torch::softmax(torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(double(dh)), -1);
  const torch::Tensor o = torch::matmul(a, v).transpose(1, 2).reshape({S, L, d});
  return lin(o, p, prefix + ".proj");
}

/// The position code, element by element in double precision.
inline torch::Tensor ref_position_code(std::int64_t T, std::int64_t J, std::int64_t d) {
  torch::Tensor pe = torch::zeros({T, J, d}, torch::kFloat64);
  auto a = pe.accessor<double, 3>();
  const std::int64_t half = d / 2;
  for (std::int64_t t = 0; t < T; ++t)
    for (std::int64_t j = 0; j < J; ++j)
      for (std::int64_t ch = 0; ch < d; ++ch) {
        const std::int64_t local = ch % half;
        const double pos = static_cast<double>(ch < half ? t : j);
        const double freq =
            std::pow(10000.0, -static_cast<double>(local - local % 2) / double(half));
        a[t][j][ch] = local % 2 == 0 ? std::sin(pos * freq) : std::cos(pos * freq);
      }
  return pe.to(torch::kFloat);
}

/// X [B,T,J,d] → d̄ [B,T,J,3] (before Eq. 11).
inline torch::Tensor ref_local_displacements(const ModelConfig& c, const Params& p,
                                             const std::string& prefix, torch::Tensor x) {
  const auto B = x.size(0), T = x.size(1), J = x.size(2), d = x.size(3);
  x = x + ref_position_code(T, J, d).unsqueeze(0);
  for (int l = 0; l < 2 * c.displacement.blocks; ++l) {
    const std::string lp = prefix + ".layers." + std::to_string(l);
    const bool temporal = l % 2 == 0;
    torch::Tensor mixed;
    if (c.displacement.mixer == "attention") {
      if (temporal)
        mixed = ref_attention(x.transpose(1, 2).reshape({B * J, T, d}), p, lp + ".attention",
                              c.displacement.heads)
                    .reshape({B, J, T, d})
                    .transpose(1, 2);
      else
        mixed = ref_attention(x.reshape({B * T, J, d}), p, lp + ".attention", c.displacement.heads)
                    .reshape({B, T, J, d});
    } else {
      mixed = lin(torch::cat({x, x.mean(temporal ? 1 : 2, true).expand_as(x)}, -1), p, lp + ".mix");
    }
    const torch::Tensor h = ln(x + mixed, p, lp + ".norm1");
    x = ln(h + lin(torch::relu(lin(h, p, lp + ".ffn1")), p, lp + ".ffn2"), p, lp + ".norm2");
  }
  return lin(x, p, prefix + ".head");
}

inline torch::Tensor ref_refine(const ModelConfig& c, const Params& p, const LocalSensing& s,
                                const torch::Tensor& joints) {
  const torch::Tensor R = s.rotations;
  const torch::Tensor local_joint =
      torch::matmul(R.transpose(-1, -2), (joints - s.origins).unsqueeze(-1)).squeeze(-1);
  // Network units: joints over the hand scale, local xyz over the radius, displacements back.
  torch::Tensor e =
      lin(torch::relu(lin(local_joint / GearsModelImpl::kHandScale, p, "embed.mlp.0")), p,
          "embed.mlp.2");
  torch::Tensor f = torch::zeros({joints.size(0), joints.size(1), 21, c.local_net.out});
  if (c.use_local_features()) {
    const torch::Tensor pts =
        torch::cat({s.points.narrow(-1, 0, 3) / c.local.radius, s.points.narrow(-1, 3, 4)}, -1);
    f = ref_local(c, p, pts);
  }
  const torch::Tensor dbar = GearsModelImpl::kDisplacementScale *
                             ref_local_displacements(c, p, "displacement", torch::cat({f, e}, -1));
  torch::Tensor dw = torch::matmul(R, dbar.unsqueeze(-1)).squeeze(-1);
  dw.select(2, 0).zero_();
  return joints + dw;
}

/// Random rotations [..., 3, 3] from normalised Gaussian quaternions.
inline torch::Tensor random_rotations(torch::IntArrayRef batch) {
  std::vector<std::int64_t> shape(batch.begin(), batch.end());
  shape.push_back(4);
  torch::Tensor q = torch::randn(shape);
  q = q / q.norm(2, -1, true);
  const torch::Tensor w = q.select(-1, 0), x = q.select(-1, 1), y = q.select(-1, 2),
                      z = q.select(-1, 3);
  torch::Tensor R =
      torch::stack({1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                    2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                    2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)},
                   -1);
  std::vector<std::int64_t> out(batch.begin(), batch.end());
  out.push_back(3);
  out.push_back(3);
  return R.view(out);
}

/// Local points [B,T,J,K,7]: Gaussian xyz (≈ radius scale) and unit normals; a random share of
/// the K slots is padding (mask 0, garbage coordinates), some joints have no points at all.
inline torch::Tensor random_local_points(std::int64_t B, std::int64_t T, std::int64_t J,
                                         std::int64_t K, double valid_share = 0.6) {
  torch::Tensor xyz = torch::randn({B, T, J, K, 3}) * 0.02;
  torch::Tensor n = torch::randn({B, T, J, K, 3});
  n = n / n.norm(2, -1, true);
  torch::Tensor mask = (torch::rand({B, T, J, K, 1}) < valid_share).to(torch::kFloat);
  mask.select(2, 0).zero_();  // the wrist senses nothing here
  torch::Tensor pts = torch::cat({xyz, n, mask}, -1);
  // Padding slots carry garbage: it must never matter.
  pts = torch::where(mask > 0.5, pts, torch::cat({torch::randn({B, T, J, K, 6}) * 5, mask}, -1));
  return pts;
}

/// A small configuration for fast tests.
inline ModelConfig tiny_config() {
  ModelConfig c;
  c.name = "tiny";
  c.cube.num_points = 32;
  c.local.max_points = 8;
  c.joint_init.encoder_hidden = {16, 32};
  c.joint_init.object_feature = 16;
  c.joint_init.head_hidden = {64, 64};
  c.joint_init.dropout = 0.0;
  c.local_net.hidden = {16, 32, 32};
  c.local_net.out = 32;
  c.local_net.embed_hidden = {16};
  c.local_net.embed_out = 32;
  c.displacement.heads = 2;
  c.displacement.ffn = 64;
  c.displacement.dropout = 0.0;
  return c;
}

}  // namespace gears::test
