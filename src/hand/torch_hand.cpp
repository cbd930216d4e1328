/// @file
/// @brief Batched LibTorch linear blend skinning, the tensor twin of pose_hand.cpp.
#include "gears/hand/torch_hand.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "gears/core/error.hpp"

namespace gears {

namespace {

using torch::indexing::Slice;

/// MANO's kintree has depth 3 below the wrist: the 5 knuckles, then the 5 middle joints,
/// then the 5 distal joints. Forward kinematics runs one batched step per level.
const std::array<std::array<int64_t, 5>, 3> kLevels = {{
    {1, 4, 7, 10, 13},
    {2, 5, 8, 11, 14},
    {3, 6, 9, 12, 15},
}};

torch::Tensor level_index(int l) {
  return torch::tensor(std::vector<int64_t>(kLevels[l].begin(), kLevels[l].end()), torch::kLong);
}

/// Position of each joint in the concatenation [0, level 1, level 2, level 3].
torch::Tensor unlevel_index() {
  std::vector<int64_t> inv(kNumSkinJoints);
  inv[0] = 0;
  for (int l = 0; l < 3; ++l)
    for (int i = 0; i < 5; ++i) inv[kLevels[l][i]] = 1 + 5 * l + i;
  return torch::tensor(inv, torch::kLong);
}

/// Product of stacks of 3×3 matrices [..., 3, 3] by broadcasting: far cheaper on the CPU
/// than a batched GEMM call per 3×3 pair.
torch::Tensor mat3_mul(const torch::Tensor& A, const torch::Tensor& B) {
  return (A.unsqueeze(-1) * B.unsqueeze(-3)).sum(-2);
}

torch::Tensor to_tensor(const MatrixXfR& m) {
  return torch::from_blob(const_cast<float*>(m.data()), {m.rows(), m.cols()}, torch::kFloat32)
      .clone();
}

std::string sizes(const torch::Tensor& t) {
  std::ostringstream s;
  s << t.sizes();
  return s.str();
}

/// The hand's tables that skinning single (frame, vertex) pairs reads (SkinPairs).
struct PairTables {
  torch::Tensor v_template;  ///< [V, 3]
  torch::Tensor shapedirs;   ///< [3V, S]
  torch::Tensor joints;      ///< int64 [V, K]: the joints of each vertex's nonzero weights
  torch::Tensor weights;     ///< [V, K] those weights (unused slots weigh 0)
};

/// Linear blend skinning of single (frame, vertex) pairs as one autograd node of plain loops,
/// the blend of TorchHandImpl::skin's GEMM for a few pairs. Pair p, vertex v in frame f, is
/// M_p [x_p; 1] + transl_f with the rest position x_p = v̄_v + S_v β_f (+ offset_p, the pose
/// blend shapes where the hand has them) and M_p = Σ_s w_vs A_{f, j_vs} over its K weights.
/// Inputs: A [B, 16, 12] row-major 3×4 rest → posed transforms, betas [B, S'], transl [B, 3],
/// offsets [P, 3] or empty; frames and vertices int64 [P]. Differentiable (once) in A,
/// betas, transl and offsets.
class SkinPairs : public torch::autograd::Function<SkinPairs> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& A,
                               const torch::Tensor& betas, const torch::Tensor& transl,
                               const torch::Tensor& offsets, const torch::Tensor& frames,
                               const torch::Tensor& vertices, const PairTables& tables) {
    const Pairs pairs{A.contiguous(),      betas.contiguous(),    offsets.contiguous(),
                      frames.contiguous(), vertices.contiguous(), tables};
    ctx->save_for_backward({pairs.A, pairs.betas, pairs.offsets, pairs.frames, pairs.vertices});
    ctx->saved_data["v_template"] = tables.v_template;
    ctx->saved_data["shapedirs"] = tables.shapedirs;
    ctx->saved_data["joints"] = tables.joints;
    ctx->saved_data["weights"] = tables.weights;
    ctx->saved_data["batch"] = transl.size(0);
    auto out = transl.index_select(0, pairs.frames).contiguous();  // [P, 3], the translation
    dispatch(A, [&](auto zero) {
      using S = decltype(zero);
      S* po = out.data_ptr<S>();
      pairs.each<S>([&](int64_t p, int64_t, int64_t, const S* M, const S* x) {
        for (int r = 0; r < 3; ++r)
          po[3 * p + r] +=
              M[4 * r] * x[0] + M[4 * r + 1] * x[1] + M[4 * r + 2] * x[2] + M[4 * r + 3];
      });
    });
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    const auto saved = ctx->get_saved_variables();
    const PairTables tables{
        ctx->saved_data["v_template"].toTensor(), ctx->saved_data["shapedirs"].toTensor(),
        ctx->saved_data["joints"].toTensor(), ctx->saved_data["weights"].toTensor()};
    const Pairs pairs{saved[0], saved[1], saved[2], saved[3], saved[4], tables};
    const auto g = grad_out[0].contiguous();
    auto dA = torch::zeros_like(pairs.A);
    auto dbetas = torch::zeros_like(pairs.betas);
    auto dtransl = torch::zeros({ctx->saved_data["batch"].toInt(), 3}, pairs.A.options());
    auto dx = torch::empty_like(g);  // ∂/∂x_p, also the offsets' gradient
    dispatch(pairs.A, [&](auto zero) {
      using S = decltype(zero);
      const S* pg = g.data_ptr<S>();
      S* pdA = dA.data_ptr<S>();
      S* pdb = dbetas.data_ptr<S>();
      S* pdx = dx.data_ptr<S>();
      S* pdt = dtransl.data_ptr<S>();
      const S* dirs = tables.shapedirs.data_ptr<S>();
      const int64_t* pj = tables.joints.data_ptr<int64_t>();
      const S* pw = tables.weights.data_ptr<S>();
      const int64_t K = tables.joints.size(1), NS = pairs.betas.size(1),
                    SD = tables.shapedirs.size(1);
      pairs.each<S>([&](int64_t p, int64_t f, int64_t v, const S* M, const S* x) {
        const S* gp = pg + 3 * p;
        S* gx = pdx + 3 * p;
        for (int c = 0; c < 3; ++c) pdt[3 * f + c] += gp[c];  // ∂/∂transl_f = g
        for (int c = 0; c < 3; ++c)                           // ∂/∂x = M₃ₓ₃ᵀ g
          gx[c] = M[c] * gp[0] + M[4 + c] * gp[1] + M[8 + c] * gp[2];
        for (int c = 0; c < 3; ++c)  // ∂/∂β_f = S_vᵀ ∂/∂x
          for (int64_t s = 0; s < NS; ++s) pdb[f * NS + s] += gx[c] * dirs[(3 * v + c) * SD + s];
        for (int64_t s = 0; s < K; ++s) {  // ∂/∂A_{f,j} = w g [x; 1]ᵀ
          const S w = pw[v * K + s];
          if (w == 0) continue;
          S* d = pdA + 12 * (f * kNumSkinJoints + pj[v * K + s]);
          for (int r = 0; r < 3; ++r) {
            const S wg = w * gp[r];
            d[4 * r] += wg * x[0];
            d[4 * r + 1] += wg * x[1];
            d[4 * r + 2] += wg * x[2];
            d[4 * r + 3] += wg;
          }
        }
      });
    });
    return {dA,
            dbetas,
            dtransl,
            pairs.offsets.numel() > 0 ? dx : torch::Tensor(),
            torch::Tensor(),
            torch::Tensor(),
            torch::Tensor()};
  }

 private:
  struct Pairs {
    torch::Tensor A, betas, offsets, frames, vertices;
    const PairTables& tables;
    /// Calls fn(p, frame, vertex, M_p, x_p) for every pair: M_p the blended 3×4 transform, x_p
    /// the rest position.
    template <class S, class Fn>
    void each(Fn&& fn) const {
      const S* pA = A.data_ptr<S>();
      const S* pb = betas.data_ptr<S>();
      const S* po = offsets.numel() > 0 ? offsets.data_ptr<S>() : nullptr;
      const S* pt = tables.v_template.data_ptr<S>();
      const S* dirs = tables.shapedirs.data_ptr<S>();
      const S* pw = tables.weights.data_ptr<S>();
      const int64_t* pf = frames.data_ptr<int64_t>();
      const int64_t* pv = vertices.data_ptr<int64_t>();
      const int64_t* pj = tables.joints.data_ptr<int64_t>();
      const int64_t P = frames.numel(), K = tables.joints.size(1), NS = betas.size(1),
                    SD = tables.shapedirs.size(1);
      for (int64_t p = 0; p < P; ++p) {
        const int64_t f = pf[p], v = pv[p];
        S x[3];
        for (int c = 0; c < 3; ++c) {
          x[c] = pt[3 * v + c] + (po ? po[3 * p + c] : S(0));
          for (int64_t s = 0; s < NS; ++s) x[c] += dirs[(3 * v + c) * SD + s] * pb[f * NS + s];
        }
        S M[12] = {};
        for (int64_t s = 0; s < K; ++s) {
          const S w = pw[v * K + s];
          if (w == 0) continue;
          const S* a = pA + 12 * (f * kNumSkinJoints + pj[v * K + s]);
          for (int i = 0; i < 12; ++i) M[i] += w * a[i];
        }
        fn(p, f, v, M, x);
      }
    }
  };

  /// fn(S{}) with S the scalar type of `t`: float or double.
  template <class Fn>
  static void dispatch(const torch::Tensor& t, Fn&& fn) {
    if (t.scalar_type() == torch::kFloat64) return fn(double{});
    GEARS_CHECK(t.scalar_type() == torch::kFloat32,
                "TorchHand: pairs are skinned in float or double");
    fn(float{});
  }
};

/// Rodrigues' formula of one axis-angle θ (a joint's local rotation), R = I + A K + B K² with
/// K the cross-product matrix of θ and K² = θθᵀ − |θ|² I; the same branches as batch_rodrigues.
struct Rodrigues {
  double th[3], A, B, cA, cB;  ///< cA, cB: ∂A/∂θ = cA θ, ∂B/∂θ = cB θ
  double K[9], K2[9];
  explicit Rodrigues(const double* aa) {
    for (int i = 0; i < 3; ++i) th[i] = aa[i];
    const double a2 = th[0] * th[0] + th[1] * th[1] + th[2] * th[2];
    if (a2 < 1e-8) {
      A = 1.0 - a2 / 6.0, B = 0.5 - a2 / 24.0, cA = -1.0 / 3.0, cB = -1.0 / 12.0;
    } else {
      const double a = std::sqrt(a2), s = std::sin(a), c = std::cos(a);
      A = s / a, B = (1.0 - c) / a2;
      cA = (a * c - s) / (a2 * a), cB = (a * s - 2.0 * (1.0 - c)) / (a2 * a2);
    }
    const double x = th[0], y = th[1], z = th[2];
    const double k[9] = {0, -z, y, z, 0, -x, -y, x, 0};
    for (int i = 0; i < 9; ++i) K[i] = k[i];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K2[3 * r + c] = th[r] * th[c] - (r == c ? a2 : 0.0);
  }
  void matrix(double* R) const {
    for (int i = 0; i < 9; ++i) R[i] = A * K[i] + B * K2[i] + (i % 4 == 0 ? 1.0 : 0.0);
  }
  /// ∂L/∂θ from ∂L/∂R (row-major g).
  void backward(const double* g, double* out) const {
    double sK = 0, sK2 = 0;
    for (int i = 0; i < 9; ++i) sK += g[i] * K[i], sK2 += g[i] * K2[i];
    const double tr = g[0] + g[4] + g[8];
    const double skew[3] = {g[7] - g[5], g[2] - g[6], g[3] - g[1]};  // ⟨g, ∂K/∂θ_i⟩
    for (int i = 0; i < 3; ++i) {
      double sym = -2.0 * th[i] * tr;  // ⟨g, ∂K²/∂θ_i⟩ = (g θ)_i + (gᵀθ)_i − 2 θ_i tr g
      for (int c = 0; c < 3; ++c) sym += (g[3 * i + c] + g[3 * c + i]) * th[c];
      out[i] = (cA * sK + cB * sK2) * th[i] + A * skew[i] + B * sym;
    }
  }
};

/// The 21 joints of a batch as one autograd node of plain loops: TorchHandImpl::kinematics
/// (paper Eq. 4: G_k = G_pa R_k, t_k = t_pa + G_pa (J_k − J_pa)) and the skinning of the 5 tip
/// vertices, with the backward written out. The fit evaluates the joints of a whole clip about
/// a hundred times, where the op-by-op graph of small tensors cost most of its time. Inputs
/// betas [B, S'], theta [B, 16, 3], transl [B, 3], float or double on the CPU; differentiable
/// (once) in all three. Outputs the joints [B, 21, 3] and the rest → posed transforms A
/// [B, 16, 12] (Kinematics::A, what SkinPairs reads). Computed in double. `buffers`: the
/// hand's tables, TorchHandImpl::joint_buffers.
class HandJoints : public torch::autograd::Function<HandJoints> {
 public:
  static torch::autograd::variable_list forward(torch::autograd::AutogradContext* ctx,
                                                const torch::Tensor& betas,
                                                const torch::Tensor& theta,
                                                const torch::Tensor& transl,
                                                const std::array<torch::Tensor, 6>& buffers) {
    const auto b = betas.to(torch::kFloat64).contiguous();
    const auto th = theta.to(torch::kFloat64).contiguous();
    const auto tr = transl.to(torch::kFloat64).contiguous();
    const Tables t(buffers);
    ctx->save_for_backward({b, th});
    ctx->saved_data["tables"] = std::vector<torch::Tensor>(t.store.begin(), t.store.end());
    ctx->saved_data["dtypes"] = std::vector<int64_t>{static_cast<int64_t>(betas.scalar_type()),
                                                     static_cast<int64_t>(theta.scalar_type()),
                                                     static_cast<int64_t>(transl.scalar_type())};
    const int64_t B = th.size(0), S = b.size(1);
    auto out = torch::empty({B, kNumJoints, 3}, torch::kFloat64);
    auto A = torch::empty({B, kNumSkinJoints, 12}, torch::kFloat64);
    double* po = out.data_ptr<double>();
    const double* ptr = tr.data_ptr<double>();
    for (int64_t f = 0; f < B; ++f) {
      const Frame k(t, b.data_ptr<double>() + f * S, S, th.data_ptr<double>() + f * 48);
      double* o = po + f * 3 * kNumJoints;
      double* a = A.data_ptr<double>() + f * kNumSkinJoints * 12;
      for (int j = 0; j < kNumSkinJoints; ++j) k.transform(j, a + 12 * j);
      for (int j = 0; j < kNumSkinJoints; ++j)
        for (int c = 0; c < 3; ++c) o[3 * j + c] = k.t[j][c] + ptr[3 * f + c];
      for (int i = 0; i < kNumFingers; ++i) {
        double M[12], x[3];
        k.tip(t, i, M, x);
        for (int r = 0; r < 3; ++r)
          o[3 * (kNumSkinJoints + i) + r] = M[4 * r] * x[0] + M[4 * r + 1] * x[1] +
                                            M[4 * r + 2] * x[2] + M[4 * r + 3] + ptr[3 * f + r];
      }
    }
    return {out.to(theta.scalar_type()), A.to(theta.scalar_type())};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    const auto saved = ctx->get_saved_variables();
    const auto& b = saved[0];
    const auto& th = saved[1];
    const std::vector<torch::Tensor> saved_tables = ctx->saved_data["tables"].toTensorVector();
    std::array<torch::Tensor, 6> buffers;
    std::copy(saved_tables.begin(), saved_tables.end(), buffers.begin());
    const Tables t(buffers);  // already double: no copies
    const auto dtypes = ctx->saved_data["dtypes"].toIntVector();
    const auto g = grad_out[0].to(torch::kFloat64).contiguous();
    const auto gA =
        grad_out[1].defined() ? grad_out[1].to(torch::kFloat64).contiguous() : torch::Tensor();
    const int64_t B = th.size(0), S = b.size(1);
    auto dbetas = torch::zeros({B, S}, torch::kFloat64);
    auto dtheta = torch::zeros({B, kNumSkinJoints, 3}, torch::kFloat64);
    auto dtransl = torch::zeros({B, 3}, torch::kFloat64);
    const double* pg = g.data_ptr<double>();
    for (int64_t f = 0; f < B; ++f) {
      const Frame k(t, b.data_ptr<double>() + f * S, S, th.data_ptr<double>() + f * 48);
      const double* gf = pg + f * 3 * kNumJoints;
      double* db = dbetas.data_ptr<double>() + f * S;
      double* dtr = dtransl.data_ptr<double>() + 3 * f;
      double dG[kNumSkinJoints][9] = {}, dt[kNumSkinJoints][3] = {}, dJ[kNumSkinJoints][3] = {},
             dR[kNumSkinJoints][9] = {};
      for (int j = 0; j < kNumJoints; ++j)
        for (int c = 0; c < 3; ++c) dtr[c] += gf[3 * j + c];
      for (int j = 0; j < kNumSkinJoints; ++j)
        for (int c = 0; c < 3; ++c) dt[j][c] += gf[3 * j + c];
      // Tip i = Σ_j w_ij (G_j (x − J_j) + t_j) + transl, x = v̄ + S β + P (R − I).
      for (int i = 0; i < kNumFingers; ++i) {
        const double* gi = gf + 3 * (kNumSkinJoints + i);
        double M[12], x[3];
        k.tip(t, i, M, x);
        for (int j = 0; j < kNumSkinJoints; ++j) {
          const double w = t.tip_weights[kNumSkinJoints * i + j];
          if (w == 0) continue;
          for (int r = 0; r < 3; ++r) {
            dt[j][r] += w * gi[r];
            for (int c = 0; c < 3; ++c) {
              dG[j][3 * r + c] += w * gi[r] * (x[c] - k.J[j][c]);
              dJ[j][c] -= w * k.G[j][3 * r + c] * gi[r];
            }
          }
        }
        double gx[3];
        for (int c = 0; c < 3; ++c) gx[c] = M[c] * gi[0] + M[4 + c] * gi[1] + M[8 + c] * gi[2];
        for (int c = 0; c < 3; ++c) {
          for (int64_t s = 0; s < S; ++s) db[s] += gx[c] * t.tip_shapedirs[(3 * i + c) * t.SD + s];
          if (t.tip_posedirs)
            for (int q = 0; q < 9 * (kNumSkinJoints - 1); ++q)
              dR[1 + q / 9][q % 9] += gx[c] * t.tip_posedirs[(3 * i + c) * 135 + q];
        }
      }
      // A_j = [G_j | t_j − G_j J_j].
      if (gA.defined()) {
        const double* ga = gA.data_ptr<double>() + f * kNumSkinJoints * 12;
        for (int j = 0; j < kNumSkinJoints; ++j)
          for (int r = 0; r < 3; ++r) {
            const double gt = ga[12 * j + 4 * r + 3];
            dt[j][r] += gt;
            for (int c = 0; c < 3; ++c) {
              dG[j][3 * r + c] += ga[12 * j + 4 * r + c] - gt * k.J[j][c];
              dJ[j][c] -= k.G[j][3 * r + c] * gt;
            }
          }
      }
      // The chain, children before parents (every parent has the smaller index).
      for (int j = kNumSkinJoints - 1; j >= 1; --j) {
        const int p = kJointParents[j];
        const double* Gp = k.G[p];
        for (int r = 0; r < 3; ++r) {
          dt[p][r] += dt[j][r];
          for (int c = 0; c < 3; ++c) {
            dG[p][3 * r + c] += dt[j][r] * (k.J[j][c] - k.J[p][c]);
            const double gJ = Gp[3 * r + c] * dt[j][r];  // (G_pa^T dt)_c, summed over r
            dJ[j][c] += gJ;
            dJ[p][c] -= gJ;
          }
        }
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            double a = 0, d = 0;
            for (int m = 0; m < 3; ++m) {
              a += dG[j][3 * r + m] * k.R[j][3 * c + m];  // (dG_k R_kᵀ)_rc
              d += Gp[3 * m + r] * dG[j][3 * m + c];      // (G_paᵀ dG_k)_rc
            }
            dG[p][3 * r + c] += a;
            dR[j][3 * r + c] += d;
          }
      }
      for (int i = 0; i < 9; ++i) dR[0][i] += dG[0][i];
      for (int c = 0; c < 3; ++c) dJ[0][c] += dt[0][c];
      for (int j = 0; j < kNumSkinJoints; ++j)
        for (int c = 0; c < 3; ++c)
          for (int64_t s = 0; s < S; ++s) db[s] += dJ[j][c] * t.J_shapedirs[(3 * j + c) * t.JD + s];
      double* dth = dtheta.data_ptr<double>() + f * 48;
      for (int j = 0; j < kNumSkinJoints; ++j) k.rot[j].backward(dR[j], dth + 3 * j);
    }
    const auto as = [&](const torch::Tensor& x, int i) {
      return x.to(static_cast<torch::ScalarType>(dtypes[i]));
    };
    return {as(dbetas, 0), as(dtheta, 1), as(dtransl, 2), torch::Tensor()};
  }

 private:
  /// The tables as double arrays (in joint_buffers' order); tip_posedirs null without pose
  /// blend shapes.
  struct Tables {
    std::array<torch::Tensor, 6> store;  ///< the buffers in double, contiguous
    const double *J_template, *J_shapedirs, *tip_template, *tip_shapedirs, *tip_posedirs,
        *tip_weights;
    int64_t JD, SD;  ///< row lengths of the shape directions
    explicit Tables(const std::array<torch::Tensor, 6>& buffers) {
      const double* out[6];
      for (int i = 0; i < 6; ++i) {
        store[i] = buffers[i].to(torch::kFloat64).contiguous();
        out[i] = store[i].numel() ? store[i].data_ptr<double>() : nullptr;
      }
      J_template = out[0], J_shapedirs = out[1], tip_template = out[2], tip_shapedirs = out[3];
      tip_posedirs = out[4], tip_weights = out[5];
      JD = store[1].size(1), SD = store[3].size(1);
    }
  };

  /// One frame's forward kinematics: rest joints J, local rotations R, world rotations G and
  /// joint positions t (before transl).
  struct Frame {
    double J[kNumSkinJoints][3], R[kNumSkinJoints][9], G[kNumSkinJoints][9], t[kNumSkinJoints][3];
    std::vector<Rodrigues> rot;
    const double* beta;
    int64_t S;
    Frame(const Tables& tb, const double* b, int64_t num_betas, const double* theta)
        : beta(b), S(num_betas) {
      for (int j = 0; j < kNumSkinJoints; ++j)
        for (int c = 0; c < 3; ++c) {
          J[j][c] = tb.J_template[3 * j + c];
          for (int64_t s = 0; s < S; ++s) J[j][c] += tb.J_shapedirs[(3 * j + c) * tb.JD + s] * b[s];
        }
      rot.reserve(kNumSkinJoints);
      for (int j = 0; j < kNumSkinJoints; ++j) {
        rot.emplace_back(theta + 3 * j);
        rot.back().matrix(R[j]);
      }
      std::copy(R[0], R[0] + 9, G[0]);
      std::copy(J[0], J[0] + 3, t[0]);
      for (int j = 1; j < kNumSkinJoints; ++j) {
        const int p = kJointParents[j];
        for (int r = 0; r < 3; ++r) {
          t[j][r] = t[p][r];
          for (int c = 0; c < 3; ++c) {
            t[j][r] += G[p][3 * r + c] * (J[j][c] - J[p][c]);
            double s = 0;
            for (int m = 0; m < 3; ++m) s += G[p][3 * r + m] * R[j][3 * m + c];
            G[j][3 * r + c] = s;
          }
        }
      }
    }
    /// Joint j's rest → posed transform [G_j | t_j − G_j J_j], row-major 3×4.
    void transform(int j, double* a) const {
      for (int r = 0; r < 3; ++r) {
        a[4 * r + 3] = t[j][r];
        for (int c = 0; c < 3; ++c) {
          a[4 * r + c] = G[j][3 * r + c];
          a[4 * r + 3] -= G[j][3 * r + c] * J[j][c];
        }
      }
    }
    /// Tip i's blended 3×4 transform M = Σ_j w_ij [G_j | t_j − G_j J_j] and rest position x.
    void tip(const Tables& tb, int i, double* M, double* x) const {
      for (int c = 0; c < 3; ++c) {
        x[c] = tb.tip_template[3 * i + c];
        for (int64_t s = 0; s < S; ++s) x[c] += tb.tip_shapedirs[(3 * i + c) * tb.SD + s] * beta[s];
        if (tb.tip_posedirs)
          for (int q = 0; q < 9 * (kNumSkinJoints - 1); ++q)
            x[c] += tb.tip_posedirs[(3 * i + c) * 135 + q] *
                    (R[1 + q / 9][q % 9] - (q % 9 % 4 == 0 ? 1.0 : 0.0));
      }
      std::fill(M, M + 12, 0.0);
      for (int j = 0; j < kNumSkinJoints; ++j) {
        const double w = tb.tip_weights[kNumSkinJoints * i + j];
        if (w == 0) continue;
        double a[12];
        transform(j, a);
        for (int e = 0; e < 12; ++e) M[e] += w * a[e];
      }
    }
  };
};

/// The pose blend-shape feature (R − I) of the 15 local joints, [B, 135].
torch::Tensor pose_feature(const torch::Tensor& R) {
  const auto eye = torch::eye(3, R.options());
  return (R.index({Slice(), Slice(1)}) - eye).reshape({R.size(0), 9 * (kNumSkinJoints - 1)});
}

}  // namespace

torch::Tensor batch_rodrigues(const torch::Tensor& aa) {
  const auto a2 = (aa * aa).sum(-1, /*keepdim=*/true).unsqueeze(-1);  // [..., 1, 1]
  // Both branches are evaluated, so the large-angle branch must not see a zero denominator
  // (its NaN gradient would leak through where()).
  const auto small = a2 < 1e-8;
  const auto a2s = torch::where(small, torch::ones_like(a2), a2);
  const auto a = torch::sqrt(a2s);
  const auto A = torch::where(small, 1.0 - a2 / 6.0, torch::sin(a) / a);
  const auto B = torch::where(small, 0.5 - a2 / 24.0, (1.0 - torch::cos(a)) / a2s);
  const auto x = aa.select(-1, 0), y = aa.select(-1, 1), z = aa.select(-1, 2);
  const auto o = torch::zeros_like(x);
  auto new_sizes = aa.sizes().vec();
  new_sizes.back() = 3;
  new_sizes.push_back(3);
  const auto K = torch::stack({o, -z, y, z, o, -x, -y, x, o}, -1).view(new_sizes);
  const auto eye = torch::eye(3, aa.options());
  // K² = a aᵀ − |a|² I.
  const auto K2 = aa.unsqueeze(-1) * aa.unsqueeze(-2) - a2 * eye;
  return eye + A * K + B * K2;
}

TorchHandImpl::TorchHandImpl(const HandModel& model) {
  model.validate("TorchHand");
  m_num_betas = model.num_betas();
  m_num_verts = model.num_verts();
  m_has_pca = model.has_pca();
  // The open hand has zero pose blend shapes: skipping them saves a [B,135]·[135,3V] GEMM.
  m_has_posedirs = model.posedirs.size() > 0 && model.posedirs.cwiseAbs().maxCoeff() > 0.0f;
  const int V = m_num_verts;

  m_all.v_template = register_buffer("v_template", to_tensor(model.v_template));
  m_all.shapedirs = register_buffer("shapedirs", to_tensor(model.shapedirs));
  m_all.posedirs = register_buffer("posedirs", to_tensor(model.posedirs));
  m_all.weights = register_buffer("weights", to_tensor(model.weights));

  // Each vertex's nonzero weights, for skinning single (frame, vertex) pairs.
  int K = 1;
  for (int i = 0; i < V; ++i)
    K = std::max(K, static_cast<int>((model.weights.row(i).array() != 0.0f).count()));
  MatrixXfR weight_values = MatrixXfR::Zero(V, K);
  std::vector<int64_t> weight_joints(static_cast<size_t>(V) * K, 0);
  for (int i = 0; i < V; ++i)
    for (int j = 0, slot = 0; j < kNumSkinJoints; ++j)
      if (model.weights(i, j) != 0.0f) {
        weight_values(i, slot) = model.weights(i, j);
        weight_joints[static_cast<size_t>(i) * K + slot++] = j;
      }
  m_weight_values = register_buffer("weight_values", to_tensor(weight_values));
  m_weight_joints = torch::tensor(weight_joints, torch::kLong).view({V, K});

  std::vector<int64_t> tips(model.tip_vertex_ids.begin(), model.tip_vertex_ids.end());
  // Integer tensors stay unregistered: Module::to(dtype) would convert them to floats.
  m_tip_ids = torch::tensor(tips, torch::kLong);
  const VertexSet tip_set = select(m_tip_ids);
  m_tips.v_template = register_buffer("tip_template", tip_set.v_template);
  m_tips.shapedirs = register_buffer("tip_shapedirs", tip_set.shapedirs);
  m_tips.posedirs = register_buffer("tip_posedirs", tip_set.posedirs);
  m_tips.weights = register_buffer("tip_weights", tip_set.weights);

  // The regressor is linear, so shaped rest joints are J_template + J_shapedirs β and the
  // [16, V] regressor never touches a batch.
  const auto jr = to_tensor(model.J_regressor);
  m_J_template = register_buffer("J_template", jr.matmul(m_all.v_template));
  const auto sd = m_all.shapedirs.view({V, 3, m_num_betas});
  m_J_shapedirs = register_buffer(
      "J_shapedirs", torch::einsum("jv,vcs->jcs", {jr, sd}).reshape({3 * kNumSkinJoints, -1}));

  Faces f = model.faces;
  m_faces = torch::from_blob(f.data(), {f.rows(), 3}, torch::kInt32).to(torch::kLong).clone();
  if (model.has_joint_limits())
    m_joint_limits = register_buffer("joint_limits", to_tensor(model.joint_limits));
  if (m_has_pca) {
    m_hands_components = register_buffer("hands_components", to_tensor(model.hands_components));
    Eigen::VectorXf mean = model.hands_mean;
    m_hands_mean =
        register_buffer("hands_mean", torch::from_blob(mean.data(), {45}, torch::kFloat32).clone());
  }
}

void TorchHandImpl::check_inputs(const torch::Tensor& betas, const torch::Tensor& theta,
                                 const torch::Tensor& transl) const {
  GEARS_CHECK(theta.dim() == 3 && theta.size(1) == kNumSkinJoints && theta.size(2) == 3,
              "TorchHand: theta must be [B,16,3] axis-angle, got ", sizes(theta));
  const int64_t B = theta.size(0);
  GEARS_CHECK(betas.dim() == 2 && betas.size(0) == B && betas.size(1) <= m_num_betas,
              "TorchHand: betas must be [B,S'] with B = ", B, " and S' <= ", m_num_betas, ", got ",
              sizes(betas));
  GEARS_CHECK(transl.dim() == 2 && transl.size(0) == B && transl.size(1) == 3,
              "TorchHand: transl must be [B,3] with B = ", B, ", got ", sizes(transl));
}

torch::Tensor TorchHandImpl::rest_joints(const torch::Tensor& betas) const {
  const int64_t B = betas.size(0), S = betas.size(1);
  auto J = m_J_template.unsqueeze(0).expand({B, kNumSkinJoints, 3});
  if (S == 0) return J.contiguous();
  return J +
         betas.matmul(m_J_shapedirs.index({Slice(), Slice(0, S)}).t()).view({B, kNumSkinJoints, 3});
}

torch::Tensor TorchHandImpl::rest_skeleton(const torch::Tensor& betas) const {
  const int64_t B = betas.size(0), S = betas.size(1);
  auto tips = m_tips.v_template.unsqueeze(0).expand({B, kNumFingers, 3});
  if (S > 0)
    tips =
        tips +
        betas.matmul(m_tips.shapedirs.index({Slice(), Slice(0, S)}).t()).view({B, kNumFingers, 3});
  return torch::cat({rest_joints(betas), tips}, 1);
}

TorchHandImpl::VertexSet TorchHandImpl::select(const torch::Tensor& ids) const {
  // Row 3i + c of the shape and pose blend shapes is coordinate c of vertex i.
  const auto cpu_ids = ids.to(torch::kCPU, torch::kLong);
  const auto rows =
      (3 * cpu_ids.unsqueeze(1) + torch::arange(3, torch::kLong).unsqueeze(0)).reshape({-1});
  const auto dev = m_all.v_template.device();
  VertexSet set;
  set.v_template = m_all.v_template.index_select(0, cpu_ids.to(dev));
  set.shapedirs = m_all.shapedirs.index_select(0, rows.to(dev));
  set.posedirs = m_all.posedirs.index_select(0, rows.to(dev));
  set.weights = m_all.weights.index_select(0, cpu_ids.to(dev));
  return set;
}

torch::Tensor TorchHandImpl::skeleton_and_tips(const torch::Tensor& transforms,
                                               const torch::Tensor& tips) {
  return torch::cat({transforms.index({Slice(), Slice(), Slice(0, 3), 3}), tips}, 1);
}

TorchHandImpl::Kinematics TorchHandImpl::kinematics(const torch::Tensor& betas,
                                                    const torch::Tensor& theta) const {
  const int64_t B = theta.size(0);
  Kinematics k;
  k.J = rest_joints(betas);      // [B, 16, 3]
  k.R = batch_rodrigues(theta);  // [B, 16, 3, 3]
  const auto& J = k.J;
  const auto& R = k.R;

  // Forward kinematics level by level: G_k = G_pa R_k, t_k = t_pa + G_pa (J_k − J_pa).
  std::vector<torch::Tensor> Gs = {R.index({Slice(), Slice(0, 1)})};
  std::vector<torch::Tensor> ts = {J.index({Slice(), Slice(0, 1)})};
  for (int l = 0; l < 3; ++l) {
    const auto idx = level_index(l).to(theta.device());
    const auto Gp = l == 0 ? Gs[0].expand({B, 5, 3, 3}) : Gs.back();
    const auto tp = l == 0 ? ts[0].expand({B, 5, 3}) : ts.back();
    const auto Jp = l == 0 ? J.index({Slice(), Slice(0, 1)}).expand({B, 5, 3})
                           : J.index_select(1, level_index(l - 1).to(theta.device()));
    const auto Jk = J.index_select(1, idx);
    Gs.push_back(mat3_mul(Gp, R.index_select(1, idx)));
    ts.push_back(tp + (Gp * (Jk - Jp).unsqueeze(-2)).sum(-1));
  }
  const auto inv = unlevel_index().to(theta.device());
  k.G = torch::cat(Gs, 1).index_select(1, inv);  // [B, 16, 3, 3]
  k.t = torch::cat(ts, 1).index_select(1, inv);  // [B, 16, 3]

  // Transforms relative to the rest pose: x ↦ G (x − J) + t.
  const auto a = k.t - (k.G * J.unsqueeze(-2)).sum(-1);
  k.A = torch::cat({k.G, a.unsqueeze(-1)}, -1).view({B, kNumSkinJoints, 12});
  return k;
}

torch::Tensor TorchHandImpl::world_transforms(const Kinematics& k, const torch::Tensor& transl) {
  const int64_t B = k.G.size(0);
  const auto top = torch::cat({k.G, (k.t + transl.unsqueeze(1)).unsqueeze(-1)}, -1);
  auto bottom = torch::zeros({B, kNumSkinJoints, 1, 4}, k.G.options());
  bottom.index_put_({"...", 3}, 1.0);
  return torch::cat({top, bottom}, -2);
}

torch::Tensor TorchHandImpl::skin(const VertexSet& set, const torch::Tensor& betas,
                                  const Kinematics& k, const torch::Tensor& transl) const {
  const int64_t B = k.R.size(0), S = betas.size(1), N = set.v_template.size(0);
  auto v = set.v_template.unsqueeze(0).expand({B, N, 3});
  if (S > 0) v = v + betas.matmul(set.shapedirs.index({Slice(), Slice(0, S)}).t()).view({B, N, 3});
  if (m_has_posedirs) v = v + pose_feature(k.R).matmul(set.posedirs.t()).view({B, N, 3});

  // The transforms blended per vertex, one GEMM over the whole batch: [N, 16] · [16, B·12].
  const auto T = set.weights.matmul(k.A.permute({1, 0, 2}).reshape({kNumSkinJoints, B * 12}))
                     .view({N, B, 3, 4})
                     .permute({1, 0, 2, 3});  // [B, N, 3, 4]
  return (T.index({"...", Slice(0, 3)}) * v.unsqueeze(-2)).sum(-1) + T.index({"...", 3}) +
         transl.unsqueeze(1);
}

TorchHandOutput TorchHandImpl::forward(const torch::Tensor& betas, const torch::Tensor& theta,
                                       const torch::Tensor& transl) {
  check_inputs(betas, theta, transl);
  const Kinematics k = kinematics(betas, theta);
  TorchHandOutput out;
  out.verts = skin(m_all, betas, k, transl);
  out.transforms = world_transforms(k, transl);
  out.joints = skeleton_and_tips(out.transforms,
                                 out.verts.index_select(1, m_tip_ids.to(out.verts.device())));
  return out;
}

std::array<torch::Tensor, 6> TorchHandImpl::joint_buffers(int64_t num_betas) const {
  const auto first = Slice(0, num_betas);
  return {m_J_template,
          m_J_shapedirs.index({Slice(), first}),
          m_tips.v_template,
          m_tips.shapedirs.index({Slice(), first}),
          m_has_posedirs ? m_tips.posedirs : torch::zeros({0}),
          m_tips.weights};
}

torch::Tensor TorchHandImpl::joints(const torch::Tensor& betas, const torch::Tensor& theta,
                                    const torch::Tensor& transl) {
  check_inputs(betas, theta, transl);
  if (theta.device().is_cpu() && m_J_template.device().is_cpu())
    return HandJoints::apply(betas, theta, transl, joint_buffers(betas.size(1)))[0];
  const Kinematics k = kinematics(betas, theta);
  return skeleton_and_tips(world_transforms(k, transl), skin(m_tips, betas, k, transl));
}

std::pair<torch::Tensor, torch::Tensor> TorchHandImpl::joints_and_vertices_at(
    const torch::Tensor& frame_ids, const torch::Tensor& vertex_ids, const torch::Tensor& betas,
    const torch::Tensor& theta, const torch::Tensor& transl) {
  check_inputs(betas, theta, transl);
  const int64_t B = theta.size(0);
  const auto dev = m_all.v_template.device();
  GEARS_CHECK(dev.is_cpu() && theta.device().is_cpu(),
              "TorchHand: joints_and_vertices_at runs on the CPU (the hand is on ", dev.str(),
              ", theta on ", theta.device().str(), ")");
  const auto frames = frame_ids.to(torch::kCPU, torch::kLong).reshape({-1});
  const auto ids = vertex_ids.to(torch::kCPU, torch::kLong).reshape({-1});
  const int64_t P = ids.numel();
  GEARS_CHECK(frames.numel() == P, "TorchHand: ", frames.numel(), " frame ids for ", P,
              " vertex ids");
  GEARS_CHECK(P == 0 || (ids.min().item<int64_t>() >= 0 && ids.max().item<int64_t>() < m_num_verts),
              "TorchHand: vertex ids must lie in [0, ", m_num_verts, ")");
  GEARS_CHECK(P == 0 || (frames.min().item<int64_t>() >= 0 && frames.max().item<int64_t>() < B),
              "TorchHand: frame ids must lie in [0, ", B, ")");
  // The joints and the transforms of every frame in one node; SkinPairs blends the latter.
  const auto joints_and_A = HandJoints::apply(betas, theta, transl, joint_buffers(betas.size(1)));
  const torch::Tensor& A = joints_and_A[1];

  // The pose blend shapes of each pair's vertex in its frame, where the hand has them.
  auto offsets = torch::zeros({0}, A.options());
  if (m_has_posedirs) {
    const auto dirs = m_all.posedirs.view({m_num_verts, 3, -1}).index_select(0, ids);
    offsets =
        (dirs * pose_feature(batch_rodrigues(theta)).index_select(0, frames).unsqueeze(1)).sum(-1);
  }
  const PairTables tables{m_all.v_template, m_all.shapedirs, m_weight_joints, m_weight_values};
  auto verts = SkinPairs::apply(A, betas.to(A.dtype()), transl, offsets, frames, ids, tables);
  return {joints_and_A[0], verts};
}

torch::Tensor TorchHandImpl::pca_to_pose(const torch::Tensor& pca) const {
  GEARS_CHECK(m_has_pca, "TorchHand: the hand file has no hands_components (PCA pose space)");
  GEARS_CHECK(pca.dim() == 2 && pca.size(1) <= m_hands_components.size(0),
              "TorchHand: pca must be [B,N] with N <= ", m_hands_components.size(0), ", got ",
              sizes(pca));
  return m_hands_mean + pca.matmul(m_hands_components.index({Slice(0, pca.size(1))}));
}

TorchHandOutput TorchHandImpl::forward_pca(const torch::Tensor& betas, const torch::Tensor& orient,
                                           const torch::Tensor& pca, const torch::Tensor& transl) {
  const auto pose = pca_to_pose(pca);
  const auto theta = torch::cat({orient.unsqueeze(1), pose.view({-1, 15, 3})}, 1);
  return forward(betas, theta, transl);
}

}  // namespace gears
