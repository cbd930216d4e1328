/// @brief The batched LibTorch optimiser of static grasp synthesis: hand vertices skinned by
/// TorchHand, the object's signed distance read from its grid with grid_sample so that it is
/// differentiable in the vertex positions, Adam in two stages.
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/hand/torch_hand.hpp"
#include "grasp_synthesis_internal.hpp"

namespace gears::detail {

namespace {

namespace F = torch::nn::functional;
using torch::indexing::Slice;

/// The hand restricted to `keep` vertices plus the support of the joint regressor, so that
/// TorchHand skins only the vertices the energy reads while the joints stay exact. Returns
/// the reduced model and, for each kept vertex, its row in it.
HandModel reduced_hand(const HandModel& hand, const std::vector<int>& keep,
                       std::vector<int>& row_of) {
  std::set<int> ids(keep.begin(), keep.end());
  for (int v = 0; v < hand.num_verts(); ++v)
    if (hand.J_regressor.col(v).cwiseAbs().maxCoeff() > 0) ids.insert(v);
  for (int t : hand.tip_vertex_ids) ids.insert(t);
  const std::vector<int> sub(ids.begin(), ids.end());
  const int n = static_cast<int>(sub.size());
  std::vector<int> map(hand.num_verts(), -1);
  for (int i = 0; i < n; ++i) map[sub[i]] = i;

  HandModel m;
  m.v_template.resize(n, 3);
  m.weights.resize(n, kNumSkinJoints);
  m.J_regressor.resize(kNumSkinJoints, n);
  m.posedirs.resize(3 * n, hand.posedirs.cols());
  m.shapedirs.resize(3 * n, hand.shapedirs.cols());
  for (int i = 0; i < n; ++i) {
    const int v = sub[i];
    m.v_template.row(i) = hand.v_template.row(v);
    m.weights.row(i) = hand.weights.row(v);
    m.J_regressor.col(i) = hand.J_regressor.col(v);
    m.posedirs.middleRows(3 * i, 3) = hand.posedirs.middleRows(3 * v, 3);
    m.shapedirs.middleRows(3 * i, 3) = hand.shapedirs.middleRows(3 * v, 3);
  }
  m.faces.resize(1, 3);
  m.faces << 0, std::min(1, n - 1), std::min(2, n - 1);  // unused: TorchHand needs one face
  m.parents = hand.parents;
  for (int f = 0; f < kNumFingers; ++f) m.tip_vertex_ids[f] = map[hand.tip_vertex_ids[f]];
  m.joint_limits = hand.joint_limits;
  m.side = hand.side;
  row_of.resize(keep.size());
  for (size_t i = 0; i < keep.size(); ++i) row_of[i] = map[keep[i]];
  return m;
}

torch::Tensor long_tensor(const std::vector<int>& v) {
  std::vector<int64_t> w(v.begin(), v.end());
  return torch::tensor(w, torch::kLong);
}

}  // namespace

struct GraspOptimizer::Impl {
  GraspSynthesisOptions options;
  TorchHand hand{nullptr};
  torch::Tensor sample_rows;  ///< [N] rows of the reduced model in the penetration term
  torch::Tensor cand_index;   ///< [11·K] positions in sample_rows of each set's candidates
  torch::Tensor cand_pad;     ///< [11, K] 1 where a candidate slot is padding
  int64_t cand_k = 0;
  torch::Tensor sdf;                 ///< [1, 1, nz, ny, nx]
  torch::Tensor normals;             ///< [1, 3, nz, ny, nx] unit outward normals (SDF gradient)
  torch::Tensor lo, hi;              ///< [3] first and last node positions
  torch::Tensor mean_pose;           ///< [45]
  torch::Tensor limit_lo, limit_hi;  ///< [45] or undefined
  float support_z = -std::numeric_limits<float>::infinity();
  torch::Tensor reach_pose;  ///< [45] the pose sequence synthesis starts the reach in

  /// Channels of `grid` at points [M, 3] → [M, C]; outside the grid box the value at the
  /// clamped point (SdfGrid's extension: the distance to the box is added by the caller).
  torch::Tensor sample(const torch::Tensor& grid, const torch::Tensor& pts) const {
    const auto u = ((pts - lo) / (hi - lo) * 2.0 - 1.0).clamp(-1.0, 1.0);
    const auto g = F::grid_sample(grid, u.view({1, 1, 1, -1, 3}),
                                  F::GridSampleFuncOptions()
                                      .mode(torch::kBilinear)
                                      .padding_mode(torch::kBorder)
                                      .align_corners(true));
    return g.view({grid.size(1), -1}).t();
  }
  /// Signed distance at points [M, 3] → [M], continued outside the grid as in SdfGrid.
  torch::Tensor signed_distance(const torch::Tensor& pts) const {
    const auto c = torch::max(torch::min(pts, hi), lo);
    const auto out = (pts - c).pow(2).sum(-1);
    return sample(sdf, pts).squeeze(-1) + torch::sqrt(out + 1e-12) - 1e-6;
  }
};

GraspOptimizer::GraspOptimizer(const HandModel& hand, const GraspHandInfo& info,
                               const SdfGrid& grid, const GraspSynthesisOptions& options,
                               float support_z)
    : m_impl(std::make_unique<Impl>()) {
  Impl& m = *m_impl;
  m.options = options;
  m.support_z = support_z;
  std::vector<int> rows;
  m.hand = TorchHand(reduced_hand(hand, info.sample, rows));
  m.sample_rows = long_tensor(rows);

  // Candidates as positions within the sample, padded to the longest part.
  std::vector<int> pos_of(hand.num_verts(), -1);
  for (size_t i = 0; i < info.sample.size(); ++i) pos_of[info.sample[i]] = static_cast<int>(i);
  // Sets 0–5: the precision candidates (pads, palm); 6–10: the power candidates of each
  // finger (whole palmar side).
  std::vector<const std::vector<int>*> sets;
  for (const auto& c : info.candidates) sets.push_back(&c);
  for (const auto& c : info.whole_finger) sets.push_back(&c);
  size_t k = 1;
  for (const auto* c : sets) k = std::max(k, c->size());
  m.cand_k = static_cast<int64_t>(k);
  const int64_t nsets = static_cast<int64_t>(sets.size());
  std::vector<int> idx(sets.size() * k, 0);
  auto pad = torch::ones({nsets, m.cand_k});
  for (size_t p = 0; p < sets.size(); ++p)
    for (size_t i = 0; i < sets[p]->size(); ++i) {
      const int s = pos_of[(*sets[p])[i]];
      GEARS_CHECK(s >= 0, "grasp synthesis: contact candidate outside the vertex sample");
      idx[p * k + i] = s;
      pad[static_cast<int64_t>(p)][static_cast<int64_t>(i)] = 0.0f;
    }
  m.cand_index = long_tensor(idx);
  m.cand_pad = pad;

  const Eigen::Vector3i d = grid.dims();
  m.sdf = torch::from_blob(const_cast<float*>(grid.values().data()), {1, 1, d.z(), d.y(), d.x()},
                           torch::kFloat32)
              .clone();
  // Central differences (one-sided at the border) give the outward normal field.
  const auto v = m.sdf[0][0];
  auto diff = [&](int dim) {
    const int64_t n = v.size(dim);
    const auto a = torch::cat({v.narrow(dim, 1, n - 1), v.narrow(dim, n - 1, 1)}, dim);
    const auto b = torch::cat({v.narrow(dim, 0, 1), v.narrow(dim, 0, n - 1)}, dim);
    return a - b;
  };
  auto g = torch::stack({diff(2), diff(1), diff(0)}, 0);  // x, y, z
  g = g / (g.norm(2, 0, true) + 1e-9);
  m.normals = g.unsqueeze(0).contiguous();
  const Vec3 lo = grid.origin();
  const Vec3 hi = lo + grid.pitch() * (d.array() - 1).cast<float>().matrix();
  m.lo = torch::tensor({lo.x(), lo.y(), lo.z()});
  m.hi = torch::tensor({hi.x(), hi.y(), hi.z()});
  Eigen::VectorXf rp = mean_hand_pose(hand);
  m.reach_pose = torch::from_blob(rp.data(), {45}, torch::kFloat32).clone();
  Eigen::VectorXf mp = info.mean_pose;
  m.mean_pose = torch::from_blob(mp.data(), {45}, torch::kFloat32).clone();
  if (hand.has_joint_limits()) {
    const MatrixXfR lim = hand.joint_limits;
    const auto l = torch::from_blob(const_cast<float*>(lim.data()), {45, 2}, torch::kFloat32);
    m.limit_lo = l.select(1, 0).clone();
    m.limit_hi = l.select(1, 1).clone();
  }
}

GraspOptimizer::~GraspOptimizer() = default;

std::vector<GraspResult> GraspOptimizer::run(const std::vector<GraspInit>& inits) {
  Impl& m = *m_impl;
  const int64_t B = static_cast<int64_t>(inits.size());
  if (B == 0) return {};
  const int64_t S = inits[0].betas.size();
  auto R0 = torch::empty({B, 3, 3});
  auto t = torch::empty({B, 3});
  auto pose = torch::empty({B, 45});
  auto betas = torch::zeros({B, S});
  auto targets_all = torch::empty({B, kGraspParts});
  auto power = torch::zeros({B, 1}, torch::kBool);
  for (int64_t b = 0; b < B; ++b) {
    const GraspInit& in = inits[static_cast<size_t>(b)];
    for (int i = 0; i < 3; ++i) {
      t[b][i] = in.transl[i];
      for (int j = 0; j < 3; ++j) R0[b][i][j] = in.rotation(i, j);
    }
    for (int i = 0; i < 45; ++i) pose[b][i] = in.pose[i];
    for (int64_t i = 0; i < S; ++i) betas[b][i] = in.betas[i];
    for (int p = 0; p < kGraspParts; ++p) targets_all[b][p] = in.targets[p];
    power[b][0] = in.power;
  }
  const auto J0 = m.hand->rest_joints(betas).select(1, 0).unsqueeze(1);  // [B, 1, 3]
  auto delta = torch::zeros({B, 3}).requires_grad_(true);
  t.requires_grad_(true);
  pose.requires_grad_(true);
  const auto zeros3 = torch::zeros({B, 1, 3});
  const auto no_transl = torch::zeros({B, 3});
  const GraspEnergyWeights& w = m.options.weights;
  // The start of the reach that sequence synthesis makes from this grasp: the hand in the
  // mean pose, reach_distance back along the palm normal (−R·ŷ). Its vertices in the hand
  // frame do not depend on the optimised pose, so they are posed once.
  const bool start_term = std::isfinite(m.support_z) && m.options.reach_distance > 0;
  torch::Tensor start_local;
  if (start_term) {
    torch::NoGradGuard no_grad;
    const auto theta0 = torch::cat({zeros3, m.reach_pose.view({1, 15, 3}).expand({B, 15, 3})}, 1);
    start_local = m.hand->forward(betas, theta0, no_transl).verts.index_select(1, m.sample_rows);
  }
  const int64_t K = m.cand_k;
  const auto pad_big = (m.cand_pad * 1.0).unsqueeze(0);  // +1 m on padding slots

  // Stage 1 pulls only the palm (power) or the thumb and index tips (precision) to the
  // surface: the rigid pre-shaped hand cannot reach every target at once, and trying makes it
  // bounce off the object.
  const auto targets1 =
      targets_all * torch::tensor({1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f}) *
      torch::where(targets_all.select(1, kPalmPart).unsqueeze(1) > 0,
                   torch::tensor({0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f}), torch::ones({kGraspParts}));
  auto energy = [&](bool with_pose) {
    const auto P = with_pose ? pose : pose.detach();
    const auto& targets = with_pose ? targets_all : targets1;
    const auto R = R0.matmul(batch_rodrigues(delta));
    const auto theta = torch::cat({zeros3, P.view({B, 15, 3})}, 1);
    const auto local =
        m.hand->forward(betas, theta, no_transl).verts.index_select(1, m.sample_rows);
    const auto world = (local - J0).matmul(R.transpose(1, 2)) + J0 + t.unsqueeze(1);  // [B,N,3]
    const int64_t N = world.size(1);
    const auto sd = m.signed_distance(world.reshape({-1, 3})).view({B, N});

    // No penetration of any sampled vertex, with a small margin for the grid's error.
    const auto pen = torch::relu(3e-4 - sd).pow(2).sum(1);
    // Contact: each target part's nearest candidate vertex to within 1 mm of the surface.
    const int64_t nsets = m.cand_pad.size(0);
    const auto cs = sd.index_select(1, m.cand_index).view({B, nsets, K}) + pad_big;
    const auto mins = cs.min(2);
    const auto d_all = std::get<0>(mins), a_all = std::get<1>(mins);  // [B, 11]
    // Power grasps take the fingers' whole-side sets, precision grasps the pads.
    auto pick = [&](const torch::Tensor& x) {
      const auto pw =
          torch::cat({x.narrow(1, kGraspParts, kNumFingers), x.narrow(1, kPalmPart, 1)}, 1);
      return torch::where(power, pw, x.narrow(1, 0, kGraspParts));
    };
    const auto dmin = pick(d_all);  // [B, 6]
    const auto set_of = pick(torch::arange(nsets).unsqueeze(0).expand({B, nsets}));
    const auto arg = a_all.gather(1, set_of);
    const auto contact = (targets * torch::relu(dmin - 1e-3)).sum(1);
    // Grasp stability: the outward normals at the contacts, weighted by how close each
    // contact is, should cancel (a force-closure proxy).
    const auto slot = m.cand_index.view({nsets, K})
                          .index_select(0, set_of.reshape({-1}))
                          .view({B, kGraspParts, K})
                          .gather(2, arg.unsqueeze(-1))
                          .squeeze(-1);  // [B, 6] sample rows
    const auto cp = world.gather(1, slot.unsqueeze(-1).expand({B, kGraspParts, 3}));
    auto n = m.sample(m.normals, cp.reshape({-1, 3})).view({B, kGraspParts, 3});
    n = n / (n.norm(2, -1, true) + 1e-6);
    // The weights are constants: through them the term would rather push contacts away.
    const auto c = (targets * torch::exp(-torch::relu(dmin) / 5e-3)).detach();
    const auto stab = (c.unsqueeze(-1) * n).sum(1).pow(2).sum(-1) / (c.sum(1) + 1e-3).pow(2);

    auto e = w.contact * contact + w.penetration * pen + w.stability * stab;
    // The table: every sampled vertex support_margin above the plane the object rests on, and
    // the reach's start start_clearance above it (a grasp whose palm faces up starts under
    // the table).
    if (std::isfinite(m.support_z))
      e = e + w.support * torch::relu(m.support_z + m.options.support_margin - world.select(2, 2))
                              .pow(2)
                              .sum(1);
    if (start_term) {
      const auto back = m.options.reach_distance * R.select(2, 1);  // −reach · palm normal
      const auto z0 = ((start_local - J0).matmul(R.transpose(1, 2)) + J0 + (t + back).unsqueeze(1))
                          .select(2, 2);
      e = e + w.support * torch::relu(m.support_z + m.options.start_clearance - z0).pow(2).sum(1);
    }
    e = e + w.pose_prior * (P - m.mean_pose).pow(2).sum(1);
    if (m.limit_lo.defined())
      e = e + w.joint_limits *
                  (torch::relu(P - m.limit_hi).pow(2) + torch::relu(m.limit_lo - P).pow(2)).sum(1);
    return e.sum();
  };

  using torch::optim::Adam;
  using torch::optim::AdamOptions;
  using torch::optim::OptimizerParamGroup;
  {
    // Stage 1: global orientation and translation bring the hand to the surface.
    std::vector<OptimizerParamGroup> groups;
    groups.emplace_back(std::vector<torch::Tensor>{delta}, std::make_unique<AdamOptions>(0.015));
    groups.emplace_back(std::vector<torch::Tensor>{t}, std::make_unique<AdamOptions>(1.5e-3));
    Adam opt(std::move(groups), AdamOptions(0.01));
    for (int it = 0; it < m.options.stage1_steps; ++it) {
      opt.zero_grad();
      energy(false).backward();
      opt.step();
    }
  }
  {
    // Stage 2: everything, the fingers close onto the surface.
    std::vector<OptimizerParamGroup> groups;
    groups.emplace_back(std::vector<torch::Tensor>{delta}, std::make_unique<AdamOptions>(0.005));
    groups.emplace_back(std::vector<torch::Tensor>{t}, std::make_unique<AdamOptions>(5e-4));
    groups.emplace_back(std::vector<torch::Tensor>{pose}, std::make_unique<AdamOptions>(0.02));
    Adam opt(std::move(groups), AdamOptions(0.01));
    for (int it = 0; it < m.options.stage2_steps; ++it) {
      opt.zero_grad();
      energy(true).backward();
      opt.step();
    }
  }

  torch::NoGradGuard no_grad;
  const auto R = R0.matmul(batch_rodrigues(delta)).contiguous();
  std::vector<GraspResult> out(static_cast<size_t>(B));
  const auto Ra = R.accessor<float, 3>();
  const auto ta = t.accessor<float, 2>();
  const auto pa = pose.accessor<float, 2>();
  for (int64_t b = 0; b < B; ++b) {
    Mat3d Rm;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rm(i, j) = Ra[b][i][j];
    GraspResult& r = out[static_cast<size_t>(b)];
    r.orient = matrix_to_axis_angle(orthonormalize(Rm)).cast<float>();
    r.transl = Vec3(ta[b][0], ta[b][1], ta[b][2]);
    r.pose.resize(45);
    for (int i = 0; i < 45; ++i) r.pose[i] = pa[b][i];
  }
  return out;
}

}  // namespace gears::detail
