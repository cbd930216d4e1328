/// @file
/// @brief Hand fitting (paper Eq. 13–14): IK warm start, then Adam and L-BFGS over the whole
/// sequence with LibTorch autograd.
#include "gears/hand/fit_hand.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <tuple>

#include <Eigen/Cholesky>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/hand/ik.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/hand/torch_hand.hpp"

namespace gears {

namespace {

using torch::indexing::Slice;

constexpr double kMm = 1000.0;         // the loss measures positions in millimetres
constexpr double kAccelEps = 1e-2;     // mm: smooths ‖j̈‖ at zero so its gradient exists
constexpr double kTranslScale = 0.01;  // translation parameters are centimetres
// The penetration term skins only the (frame, vertex) pairs within this distance of the object
// (m). They are chosen again whenever a joint has moved half this far since the last choice: a
// bone's motion is affine in position, so a vertex between its bone's joints moves no farther
// than they do, and the pairs left out stay outside and add nothing.
constexpr float kNearMargin = 0.01f;
// m: how much farther than its rest reach a vertex may lie from its heaviest bone's joint once
// posed and shaped (NearPairs).
constexpr float kPoseSlack = 0.01f;

/// The axis-angle of the same rotation (a + 2πk·â) closest to `prev`, so warm-start angles
/// do not jump by 2π between frames.
Vec3 closest_equivalent(const Vec3& a, const Vec3& prev) {
  const float angle = a.norm();
  if (angle < 1e-6f) return a;
  const Vec3 axis = a / angle;
  Vec3 best = a;
  for (int k = -1; k <= 1; k += 2) {
    const Vec3 c = axis * (angle + 2.0f * static_cast<float>(M_PI) * k);
    if ((c - prev).norm() < (best - prev).norm()) best = c;
  }
  return best;
}

torch::Tensor from_matrix(const MatrixXfR& m) {
  return torch::from_blob(const_cast<float*>(m.data()), {m.rows(), m.cols()}, torch::kFloat32)
      .clone();
}

MatrixXfR to_matrix(const torch::Tensor& t_in) {
  const auto t = t_in.detach().to(torch::kFloat32).contiguous().view({t_in.size(0), -1});
  MatrixXfR m(t.size(0), t.size(1));
  std::memcpy(m.data(), t.data_ptr<float>(), sizeof(float) * m.size());
  return m;
}

/// Gaussian temporal filter of a T by 63 joint sequence (σ in frames, truncated at 3σ,
/// renormalised at the ends). Only the warm start sees it: the IK of noisy joints is far
/// noisier than the joints (a 5 mm error on a 2 cm bone is a 14° rotation).
MatrixXfR smooth_joints(const MatrixXfR& joints, float sigma) {
  const int T = static_cast<int>(joints.rows());
  if (sigma <= 0 || T < 3) return joints;
  const int r = static_cast<int>(std::ceil(3 * sigma));
  MatrixXfR out = MatrixXfR::Zero(T, joints.cols());
  for (int t = 0; t < T; ++t) {
    float wsum = 0;
    for (int d = -r; d <= r; ++d) {
      const int s = t + d;
      if (s < 0 || s >= T) continue;
      const float w = std::exp(-0.5f * d * d / (sigma * sigma));
      out.row(t) += w * joints.row(s);
      wsum += w;
    }
    out.row(t) /= wsum;
  }
  return out;
}

/// smooth_joints of the fingers in the wrist frame (R_tᵀ (J_t − J_t,0), `orient` the wrist's
/// axis-angle per frame), put back on the unsmoothed wrist joint: smoothed in the world, a
/// fast wrist would start the fit centimetres off, which the translation then has to catch up
/// with while the fingers bend towards the targets.
MatrixXfR smooth_joints_in_wrist_frame(const MatrixXfR& joints, const Points& orient, float sigma) {
  const int T = static_cast<int>(joints.rows());
  std::vector<Mat3d> R(T);
  MatrixXfR local = joints;
  for (int t = 0; t < T; ++t) {
    R[t] = axis_angle_to_matrix(orient.row(t).transpose().cast<double>());
    const Vec3d wrist = joints.block<1, 3>(t, 0).transpose().cast<double>();
    for (int k = 1; k < kNumJoints; ++k)
      local.block<1, 3>(t, 3 * k) =
          (R[t].transpose() * (joints.block<1, 3>(t, 3 * k).transpose().cast<double>() - wrist))
              .cast<float>()
              .transpose();
  }
  MatrixXfR out = smooth_joints(local, sigma);
  for (int t = 0; t < T; ++t) {
    out.block<1, 3>(t, 0) = joints.block<1, 3>(t, 0);
    const Vec3d wrist = out.block<1, 3>(t, 0).transpose().cast<double>();
    for (int k = 1; k < kNumJoints; ++k)
      out.block<1, 3>(t, 3 * k) =
          (R[t] * out.block<1, 3>(t, 3 * k).transpose().cast<double>() + wrist)
              .cast<float>()
              .transpose();
  }
  return out;
}

/// Shape warm start: β whose rest bone lengths match the mean bone lengths of the sequence,
/// by Gauss–Newton on the (affine-in-β) rest skeleton with a small ridge term.
Eigen::VectorXf estimate_betas(const HandModel& model, const MatrixXfR& joints,
                               const Eigen::VectorXf& beta0) {
  const int S = model.num_betas(), T = static_cast<int>(joints.rows());
  if (S == 0) return beta0;
  Eigen::VectorXd len = Eigen::VectorXd::Zero(kNumJoints - 1);
  for (int t = 0; t < T; ++t)
    for (int k = 1; k < kNumJoints; ++k)
      len[k - 1] +=
          (joints.row(t).segment<3>(3 * k) - joints.row(t).segment<3>(3 * kJointParents[k])).norm();
  len /= T;
  const Points r0 = rest_skeleton(model, Eigen::VectorXf::Zero(S));
  std::vector<Points> dr(S);
  for (int s = 0; s < S; ++s) dr[s] = rest_skeleton(model, Eigen::VectorXf::Unit(S, s)) - r0;
  Eigen::VectorXd beta = beta0.cast<double>();
  const double ridge = 1e-6;  // m² per unit β²: keeps unobservable components at zero
  for (int iter = 0; iter < 3; ++iter) {
    Eigen::MatrixXd A(kNumJoints - 1, S);
    Eigen::VectorXd res(kNumJoints - 1);
    for (int k = 1; k < kNumJoints; ++k) {
      const int p = kJointParents[k];
      Eigen::Vector3d b = (r0.row(k) - r0.row(p)).transpose().cast<double>();
      std::vector<Eigen::Vector3d> db(S);
      for (int s = 0; s < S; ++s) {
        db[s] = (dr[s].row(k) - dr[s].row(p)).transpose().cast<double>();
        b += beta[s] * db[s];
      }
      const double l = b.norm();
      res[k - 1] = len[k - 1] - l;
      for (int s = 0; s < S; ++s) A(k - 1, s) = b.dot(db[s]) / std::max(l, 1e-9);
    }
    const Eigen::MatrixXd N = A.transpose() * A + ridge * Eigen::MatrixXd::Identity(S, S);
    beta += N.ldlt().solve(A.transpose() * res - ridge * beta);
  }
  return beta.cast<float>();
}

/// `count` vertices of the rest hand spread over it by farthest-point sampling from vertex 0
/// (all of them for count 0 or when the hand has no more).
torch::Tensor spread_vertices(const Points& verts, int count) {
  const int V = static_cast<int>(verts.rows());
  if (count <= 0 || count >= V) return torch::arange(V, torch::kLong);
  std::vector<int64_t> ids{0};
  Eigen::VectorXf nearest = (verts.rowwise() - verts.row(0)).rowwise().squaredNorm();
  while (static_cast<int>(ids.size()) < count) {
    Eigen::Index next = 0;
    nearest.maxCoeff(&next);
    ids.push_back(next);
    nearest = nearest.cwiseMin((verts.rowwise() - verts.row(next)).rowwise().squaredNorm());
  }
  return torch::tensor(ids, torch::kLong);
}

/// The fit's object with its poses in float, converted once: the penetration term and the
/// choice of near pairs read them for every pair at every evaluation.
class PosedObject {
 public:
  explicit PosedObject(const FitObject& object) : m_sdf(object.sdf.get()) {
    for (const RigidTransform& pose : object.poses) {
      m_R.push_back(pose.R.cast<float>());
      m_t.push_back(pose.t.cast<float>());
    }
  }
  const SdfGrid& sdf() const { return *m_sdf; }
  /// Template → world rotation of frame t.
  const Mat3& rotation(int64_t t) const { return m_R[static_cast<size_t>(t)]; }
  /// The point `world` (x, y, z; a hand vertex in frame t) in the object's template frame.
  Vec3 in_template_frame(int64_t t, const float* world) const {
    return rotation(t).transpose() *
           (Vec3(world[0], world[1], world[2]) - m_t[static_cast<size_t>(t)]);
  }

 private:
  const SdfGrid* m_sdf;
  std::vector<Mat3> m_R;
  std::vector<Vec3> m_t;
};

/// The (frame, vertex) pairs the penetration term skins: vertex vertices[p] in frame frames[p],
/// those of the candidate vertices within kNearMargin of the object.
class NearPairs {
 public:
  /// `candidates` (int64 [C]) of the hand `model`; `rest` its rest skeleton (21 by 3).
  NearPairs(const HandModel& model, const Points& rest, torch::Tensor candidates)
      : m_candidates(std::move(candidates)) {
    // Each candidate's reach from the joint of its heaviest bone b: posed, the vertex is the
    // blend Σ_k w_k y_k of points y_k rigid with bone k, each |x − J_k| from joint k, and joint
    // k lies |J_k − J_b| from joint b when the bones are neighbours (FK keeps bone lengths), so
    // |v − J_b| ≤ Σ_k w_k (|x − J_k| + |J_k − J_b|) at rest values; kPoseSlack covers the
    // shape's change and bones that are not neighbours.
    const int64_t* ids = m_candidates.data_ptr<int64_t>();
    for (int64_t i = 0; i < m_candidates.numel(); ++i) {
      const Eigen::RowVectorXf w = model.weights.row(ids[i]);
      Eigen::Index b;
      w.maxCoeff(&b);
      const Eigen::RowVector3f x = model.v_template.row(ids[i]);
      float reach = kPoseSlack;
      for (int k = 0; k < kNumSkinJoints; ++k)
        if (w[k] != 0)
          reach += w[k] * ((x - rest.row(k)).norm() + (rest.row(k) - rest.row(b)).norm());
      m_bone.push_back(static_cast<int>(b));
      m_reach.push_back(reach);
    }
  }

  torch::Tensor frames = torch::zeros({0}, torch::kLong);
  torch::Tensor vertices = torch::zeros({0}, torch::kLong);

  /// True before the first choice and once a joint of `joints` ([T, 21, 3]) has moved half of
  /// kNearMargin since the last.
  bool stale(const torch::Tensor& joints) const {
    return !m_joints.defined() ||
           (joints.detach() - m_joints).norm(2, -1).max().item<float>() > 0.5f * kNearMargin;
  }

  /// Chooses the pairs for the hand with joints `joints` ([T, 21, 3]), posed by `skin` (pairs'
  /// frames and vertices → [P, 3] positions). A candidate whose heaviest bone's joint is farther
  /// from the object than the candidate's reach plus the margin is out without skinning (the
  /// signed distance is 1-Lipschitz); the rest are skinned and kept when within the margin.
  template <class Skin>
  void choose(const PosedObject& object, const torch::Tensor& joints, Skin&& skin) {
    torch::NoGradGuard no_grad;
    m_joints = joints.detach().clone();
    const auto J = m_joints.to(torch::kFloat32).contiguous();
    const int64_t T = J.size(0), C = m_candidates.numel();
    const float* pj = J.data_ptr<float>();
    std::vector<float> joint_phi(static_cast<size_t>(T) * kNumSkinJoints);
    for (int64_t t = 0; t < T; ++t)
      for (int k = 0; k < kNumSkinJoints; ++k)
        joint_phi[t * kNumSkinJoints + k] =
            object.sdf().lower_bound(object.in_template_frame(t, pj + 3 * (t * kNumJoints + k)));
    const int64_t* ids = m_candidates.data_ptr<int64_t>();
    std::vector<int64_t> fs, vs;
    for (int64_t t = 0; t < T; ++t)
      for (int64_t i = 0; i < C; ++i)
        if (joint_phi[t * kNumSkinJoints + m_bone[i]] - m_reach[i] < kNearMargin) {
          fs.push_back(t);
          vs.push_back(ids[i]);
        }
    const auto posed = skin(torch::tensor(fs, torch::kLong), torch::tensor(vs, torch::kLong))
                           .to(torch::kFloat32)
                           .contiguous();
    const float* pv = posed.template data_ptr<float>();
    std::vector<int64_t> near_f, near_v;
    for (size_t p = 0; p < fs.size(); ++p)
      if (object.sdf().value(object.in_template_frame(fs[p], pv + 3 * p)) < kNearMargin) {
        near_f.push_back(fs[p]);
        near_v.push_back(vs[p]);
      }
    frames = torch::tensor(near_f, torch::kLong);
    vertices = torch::tensor(near_v, torch::kLong);
  }

 private:
  torch::Tensor m_candidates;
  std::vector<int> m_bone;  // each candidate's heaviest bone
  std::vector<float> m_reach;
  torch::Tensor m_joints;  // at the last choice
};

/// The penetration term Σ_(t,v) max(0, −φ_t(v))² (mm²) of the pairs' vertices `verts` ([P, 3],
/// metres; frame of each in `frames`) as a tensor whose value is the energy and whose gradient
/// is the energy's: φ and ∇φ come from the grid on the CPU, so autograd sees the term as
/// linear in the vertices at this point.
torch::Tensor penetration_term(const PosedObject& object, const torch::Tensor& frames,
                               const torch::Tensor& verts) {
  const auto v = verts.detach().to(torch::kFloat32).contiguous();
  auto grad = torch::zeros_like(v);
  const int64_t P = v.size(0);
  const float* pv = v.data_ptr<float>();
  const int64_t* pt = frames.data_ptr<int64_t>();
  float* pg = grad.data_ptr<float>();
  double energy = 0;
  for (int64_t p = 0; p < P; ++p) {
    Vec3 g;
    const float phi =
        object.sdf().value_and_gradient(object.in_template_frame(pt[p], pv + 3 * p), &g);
    if (phi >= 0) continue;
    const double depth = -phi * kMm;
    energy += depth * depth;
    // d(depth²)/dv = 2·depth·(−kMm ∇φ), ∇φ turned into the world frame.
    const Vec3 dv = static_cast<float>(-2.0 * depth * kMm) * (object.rotation(pt[p]) * g);
    pg[3 * p] = dv.x();
    pg[3 * p + 1] = dv.y();
    pg[3 * p + 2] = dv.z();
  }
  const auto linear = (verts * grad.to(verts.dtype())).sum();
  return linear - linear.detach() + energy;
}

}  // namespace

std::shared_ptr<const SdfGrid> penetration_field(const TriangleMesh& mesh) {
  const float extent = mesh.extent().maxCoeff();
  const float pitch = std::clamp(extent / 64.0f, 1e-3f, 3e-3f);
  // The fit asks only whether a point is inside or nearer than kNearMargin, so the grid need
  // not be exact beyond that (SdfGrid::build's band; 2·pitch > √3·pitch): the same fit, and
  // the field takes a fraction of the time (bench/geometry_bench BM_SdfGridBuild*).
  return std::make_shared<const SdfGrid>(
      SdfGrid::build(mesh, pitch, 0.01f, kNearMargin + 2.0f * pitch));
}

FitResult fit_hand(const HandModel& model, const MatrixXfR& joints, const FitOptions& opt) {
  const int T = static_cast<int>(joints.rows());
  GEARS_CHECK(T > 0, "fit_hand: the joint sequence is empty");
  GEARS_CHECK(joints.cols() == 3 * kNumJoints, "fit_hand: joints must be T by 63 (21 joints), got ",
              joints.cols(), " columns");
  const int S = model.num_betas();
  Eigen::VectorXf beta0 = Eigen::VectorXf::Zero(S);
  if (opt.init_betas.size() > 0) {
    GEARS_CHECK(opt.init_betas.size() <= S, "fit_hand: init_betas has ", opt.init_betas.size(),
                " entries, the hand has ", S, " shape components");
    beta0.head(opt.init_betas.size()) = opt.init_betas;
  }

  // Warm start: analytic IK of every frame (throws naming a degenerate frame).
  for (int t = 0; t < T; ++t)
    GEARS_CHECK(joints.row(t).allFinite(), "fit_hand: frame ", t, " holds NaN or inf joints");
  const bool hold_orient = opt.fixed_orient.rows() > 0;
  if (hold_orient) {
    GEARS_CHECK(opt.fixed_orient.rows() == T, "fit_hand: ", opt.fixed_orient.rows(),
                " fixed orientations for ", T, " frames");
    GEARS_CHECK(opt.fixed_orient.allFinite(), "fit_hand: the fixed orientations hold NaN or inf");
  }
  // The temporal terms on the fingers in the wrist frame (FitOptions::temporal_in_wrist_frame).
  const bool wrist_frame = hold_orient && opt.temporal_in_wrist_frame;
  const MatrixXfR start =
      wrist_frame ? smooth_joints_in_wrist_frame(joints, opt.fixed_orient, opt.warm_start_sigma)
                  : smooth_joints(joints, opt.warm_start_sigma);
  if (opt.fit_betas) beta0 = estimate_betas(model, start, beta0);
  const Points rest = rest_skeleton(model, beta0);
  MatrixXfR theta0(T, 3 * kNumSkinJoints);
  MatrixXfR transl0(T, 3);
  for (int t = 0; t < T; ++t) {
    const Points j = Eigen::Map<const Points>(start.row(t).data(), kNumJoints, 3);
    const HandTheta th = solve_ik(j, rest, t).theta();
    for (int k = 0; k < kNumSkinJoints; ++k) {
      Vec3 a = th.row(k).transpose();
      if (t > 0) a = closest_equivalent(a, theta0.row(t - 1).segment<3>(3 * k).transpose());
      theta0.row(t).segment<3>(3 * k) = a.transpose();
    }
    const Vec3 transl = ik_translation(j, rest) / kTranslScale;
    transl0.row(t) << transl.x(), transl.y(), transl.z();
  }
  const bool penetration = opt.has_penetration_term();
  if (penetration)
    GEARS_CHECK(opt.object.poses.size() == static_cast<size_t>(T),
                "fit_hand: ", opt.object.poses.size(), " object poses for ", T, " frames");
  if (hold_orient) theta0.leftCols(3) = opt.fixed_orient;

  // Intra-op threads for the fit, restored on exit (also when it throws).
  struct ThreadGuard {
    int saved = torch::get_num_threads();
    explicit ThreadGuard(int n) {
      if (n > 0) torch::set_num_threads(n);
    }
    ~ThreadGuard() { torch::set_num_threads(saved); }
  } thread_guard(opt.num_threads);

  TorchHand hand(model);
  const auto target = from_matrix(joints).view({T, kNumJoints, 3});
  auto betas = torch::from_blob(beta0.data(), {1, S}).clone().set_requires_grad(opt.fit_betas);
  const auto theta_all = from_matrix(theta0);
  auto orient = theta_all.index({Slice(), Slice(0, 3)}).clone().set_requires_grad(!hold_orient);
  auto pose = theta_all.index({Slice(), Slice(3)}).clone().set_requires_grad(true);
  // With the wrist held, the translation follows from the shape: the orientation turns the hand
  // about its rest wrist joint, so the wrist lands on fixed_wrist when transl = fixed_wrist −
  // J₀(β).
  const bool hold_wrist = opt.fixed_wrist.rows() > 0;
  if (hold_wrist)
    GEARS_CHECK(opt.fixed_wrist.rows() == T && opt.fixed_wrist.allFinite(),
                "fit_hand: ", opt.fixed_wrist.rows(), " fixed wrist positions for ", T,
                " frames (or NaN among them)");
  auto transl = from_matrix(transl0).set_requires_grad(!hold_wrist);
  const auto wrist_target = hold_wrist ? from_matrix(opt.fixed_wrist) : torch::Tensor();
  auto translation = [&]() {  // metres, [T, 3]
    if (!hold_wrist) return transl * kTranslScale;
    return wrist_target - hand->rest_joints(betas).index({Slice(), 0});
  };
  torch::Tensor lo, hi;
  if (model.has_joint_limits() && opt.w_limits > 0) {
    lo = hand->joint_limits().index({Slice(), 0});
    hi = hand->joint_limits().index({Slice(), 1});
  }

  const torch::Tensor candidates =
      penetration ? spread_vertices(model.v_template, opt.penetration_vertices) : torch::Tensor();
  std::optional<NearPairs> near;
  std::optional<PosedObject> posed_object;
  if (penetration) {
    near.emplace(model, rest, candidates);
    posed_object.emplace(opt.object);
  }

  // [T, 3, 3] wrist rotations R_t: a row vector x R_t is R_tᵀ x, the wrist frame's coordinates.
  const torch::Tensor wrist_rotations =
      wrist_frame ? batch_rodrigues(from_matrix(opt.fixed_orient)).detach() : torch::Tensor();

  FitResult res;
  torch::Tensor fitted;
  auto loss_fn = [&]() {
    const auto theta = torch::cat({orient.unsqueeze(1), pose.view({T, 15, 3})}, 1);
    const auto shape = betas.expand({T, S});
    torch::Tensor J, verts;
    if (penetration) {
      auto skin = [&](const torch::Tensor& frames, const torch::Tensor& vertices) {
        return hand->joints_and_vertices_at(frames, vertices, shape, theta, translation());
      };
      std::tie(J, verts) = skin(near->frames, near->vertices);
      if (near->stale(J)) {
        near->choose(*posed_object, J, [&](const torch::Tensor& f, const torch::Tensor& v) {
          return skin(f, v).second;
        });
        std::tie(J, verts) = skin(near->frames, near->vertices);
      }
    } else {
      J = hand->joints(shape, theta, translation());
    }
    ++res.evaluations;
    fitted = J;
    const auto Jmm = J * kMm;
    auto loss = (Jmm - target * kMm).pow(2).sum() / T;  // Eq. 13 data term
    // Eq. 14 regularisers.
    if (S > 0) loss = loss + opt.w_beta * betas.pow(2).sum();
    loss = loss + opt.w_pose / T * pose.pow(2).sum();
    if (T > 1) {
      const auto th = theta.view({T, -1});
      loss =
          loss + opt.w_smooth / T * (th.index({Slice(1)}) - th.index({Slice(0, -1)})).pow(2).sum();
    }
    if (T > 2) {
      // Eq. 14 on the world joints, or on the fingers in the wrist frame (temporal_in_wrist_frame).
      const auto Ja = wrist_rotations.defined()
                          ? torch::matmul(Jmm - Jmm.index({Slice(), Slice(0, 1)}), wrist_rotations)
                          : Jmm;
      const auto acc =
          Ja.index({Slice(2)}) - 2.0 * Ja.index({Slice(1, -1)}) + Ja.index({Slice(0, -2)});
      loss = loss + opt.w_accel / T * torch::sqrt(acc.pow(2).sum(-1) + kAccelEps * kAccelEps).sum();
    }
    if (lo.defined())
      loss = loss + opt.w_limits / T *
                        (torch::relu(pose - hi).pow(2) + torch::relu(lo - pose).pow(2)).sum();
    if (penetration)
      loss = loss + opt.w_penetration / T * penetration_term(*posed_object, near->frames, verts);
    return loss;
  };

  std::vector<torch::Tensor> params;
  if (!hold_orient) params.push_back(orient);
  params.push_back(pose);
  if (!hold_wrist) params.push_back(transl);
  if (opt.fit_betas && S > 0) params.push_back(betas);
  if (opt.adam_steps > 0) {
    torch::optim::Adam adam(params, torch::optim::AdamOptions(opt.adam_lr));
    for (int i = 0; i < opt.adam_steps; ++i) {
      adam.zero_grad();
      loss_fn().backward();
      adam.step();
    }
  }
  if (opt.lbfgs_steps > 0) {
    torch::optim::LBFGS lbfgs(params, torch::optim::LBFGSOptions(1.0)
                                          .max_iter(opt.lbfgs_steps)
                                          .history_size(20)
                                          .tolerance_grad(1e-7)
                                          .tolerance_change(1e-10)
                                          .line_search_fn("strong_wolfe"));
    lbfgs.step([&] {
      lbfgs.zero_grad();
      auto l = loss_fn();
      l.backward();
      return l;
    });
  }
  {
    torch::NoGradGuard no_grad;
    res.loss = loss_fn().item<double>();
  }
  GEARS_CHECK(std::isfinite(res.loss), "fit_hand: the optimisation diverged (loss ", res.loss,
              "); check the input joints for outliers");
  res.betas = Eigen::VectorXf::Zero(S);
  for (int s = 0; s < S; ++s) res.betas[s] = betas[0][s].item<float>();
  res.orient = to_matrix(orient);
  res.pose = to_matrix(pose);
  res.transl = to_matrix(translation());
  res.joints = to_matrix(fitted);
  res.mpjpe = gears::mpjpe(res.joints, joints);
  return res;
}

FitOptions with_known_shape(FitOptions options, const Eigen::VectorXf& betas) {
  if (betas.size()) {
    options.fit_betas = false;
    options.init_betas = betas;
  }
  return options;
}

FitOptions with_fixed_orientation(FitOptions options, const Points& orient) {
  if (orient.rows()) options.fixed_orient = orient;
  return options;
}

FitOptions with_object(FitOptions options, std::shared_ptr<const SdfGrid> sdf,
                       std::vector<RigidTransform> poses) {
  if (options.w_penetration > 0 && sdf) options.object = {std::move(sdf), std::move(poses)};
  return options;
}

FitResult fit_hand_on_wrist(const HandModel& model, const MatrixXfR& joints,
                            const Points& wrist_pos, const Points& wrist_orient,
                            const FitOptions& options) {
  GEARS_CHECK(wrist_pos.rows() == joints.rows(), "fit_hand_on_wrist: ", wrist_pos.rows(),
              " wrist positions for ", joints.rows(), " frames of joints");
  GEARS_CHECK(wrist_orient.rows() == joints.rows(), "fit_hand_on_wrist: ", wrist_orient.rows(),
              " wrist orientations for ", joints.rows(), " frames of joints");
  FitOptions held =
      options.hold_wrist_orientation ? with_fixed_orientation(options, wrist_orient) : options;
  // The penetration term would push the whole hand off its wrist, and the shift below would put
  // it back in: with the term on, the fit itself keeps the wrist on its input.
  if (held.has_penetration_term()) held.fixed_wrist = wrist_pos;
  FitResult fit = fit_hand(model, joints, held);
  for (Eigen::Index t = 0; t < joints.rows(); ++t) {
    const Eigen::RowVector3f shift = wrist_pos.row(t) - fit.joints.block<1, 3>(t, 0);
    fit.transl.row(t) += shift;
    for (int k = 0; k < 21; ++k) fit.joints.block<1, 3>(t, 3 * k) += shift;
  }
  return fit;
}

}  // namespace gears
