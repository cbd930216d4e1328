#include "gears/hand/hand_rig.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include "gears/core/error.hpp"
#include "gears/core/format.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/log.hpp"
#include "gears/core/rotation.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/hand/ik.hpp"
#include "gears/hand/pose_hand.hpp"

namespace gears {

namespace {

/// Vertex v's influences from candidate joints and their weights: the four largest positive
/// ones, largest first, renormalised so that they sum to one in float; a vertex with fewer than
/// four is padded with joint 0 at weight 0, as glTF asks.
void set_influences(const std::vector<std::pair<int, float>>& candidates, Eigen::Index v,
                    SkinnedHandTrack& rig) {
  std::vector<std::pair<int, float>> c = candidates;
  std::stable_sort(c.begin(), c.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  int used = 0;
  float sum = 0.0f;
  while (used < 4 && used < static_cast<int>(c.size()) && c[size_t(used)].second > 0.0f)
    sum += c[size_t(used++)].second;
  GEARS_CHECK(used > 0, "hand_rig: vertex ", v, " has no skinning weight");
  float kept = 0.0f;
  for (int i = 0; i < 4; ++i) {
    const float w = i < used ? c[size_t(i)].second / sum : 0.0f;
    rig.joint_ids(v, i) = i < used ? c[size_t(i)].first : 0;
    rig.joint_weights(v, i) = i + 1 == used ? 1.0f - kept : w;
    kept += w;
  }
}

/// Each vertex's four largest weights of the model, renormalised, with their joints.
void four_influences(const MatrixXfR& weights, SkinnedHandTrack& rig) {
  const Eigen::Index V = weights.rows();
  rig.joint_ids.resize(V, 4);
  rig.joint_weights.resize(V, 4);
  std::vector<std::pair<int, float>> candidates;
  for (Eigen::Index v = 0; v < V; ++v) {
    candidates.clear();
    for (int j = 0; j < weights.cols(); ++j) candidates.emplace_back(j, weights(v, j));
    set_influences(candidates, v, rig);
  }
}

/// The local poses the weights are refit over: up to kClipPoses of the clip's own frames,
/// evenly spaced, and kDrawnPoses drawn uniformly within the hand's joint limits (N(0, 0.5 rad)
/// per axis without limits), from a fixed seed so that an export is reproducible. The global
/// orientation and translation are left out: with weights that sum to one they move every
/// skinned vertex and its target alike.
constexpr int kClipPoses = 64;
constexpr int kDrawnPoses = 64;

std::vector<HandPose> refit_poses(const HandModel& model, const Sequence& seq) {
  std::vector<HandPose> poses;
  const auto T = seq.hand_pose.rows();
  const auto clip = std::min<Eigen::Index>(T, kClipPoses);
  for (Eigen::Index i = 0; i < clip; ++i) {
    const Eigen::Index t = clip == 1 ? 0 : i * (T - 1) / (clip - 1);
    poses.push_back(make_hand_pose(seq.hand_betas, Vec3::Zero(), seq.hand_pose.row(t).transpose(),
                                   Vec3::Zero()));
  }
  std::mt19937 rng(20240617);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> normal(0.0f, 0.5f);
  Eigen::VectorXf pose45(45);
  for (int p = 0; p < kDrawnPoses; ++p) {
    for (int i = 0; i < 45; ++i) {
      pose45[i] = model.has_joint_limits()
                      ? model.joint_limits(i, 0) +
                            unit(rng) * (model.joint_limits(i, 1) - model.joint_limits(i, 0))
                      : normal(rng);
    }
    poses.push_back(make_hand_pose(seq.hand_betas, Vec3::Zero(), pose45, Vec3::Zero()));
  }
  return poses;
}

/// One vertex's least-squares problem over its joints k (those with a model weight):
/// Σ_p ‖Σ_k w_k A_k^p x − u_p‖² = wᵀ normal w − 2 rhsᵀ w + targets, with A_k^p x joint k's
/// skinning of the rest vertex x in pose p and u_p the model's vertex.
struct VertexFit {
  std::vector<int> joints;  ///< at most kCandidates, the model's largest weights first
  std::vector<float> model_weights;
  Eigen::MatrixXd normal;
  Eigen::VectorXd rhs;
  double targets = 0.0;
};

/// A vertex's joints considered for its four: the largest eight of the model's (all of the
/// open hand's, which has at most seven), so that at most 70 sets of four are tried.
constexpr int kCandidates = 8;

/// The weights on the joints `subset` (indices into fit.joints) that minimise the fit with
/// Σ w = 1 and w ≥ 0 (active set: the most negative joint leaves until none is), and a small
/// pull λ‖w − w₀‖² towards the model's weights renormalised where the poses cannot tell joints
/// apart. Returns the weights and sets `residual` to the squared error they leave.
Eigen::VectorXd constrained_weights(const VertexFit& fit, std::vector<int> subset,
                                    double& residual) {
  double model_sum = 0.0;
  for (int i : subset) model_sum += fit.model_weights[size_t(i)];
  const double lambda = 1e-4 * fit.normal.trace() / static_cast<double>(fit.joints.size());
  while (true) {
    // The stationary point of the Lagrangian on the subset (a KKT system).
    const auto n = static_cast<Eigen::Index>(subset.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + 1, n + 1);
    Eigen::VectorXd b(n + 1);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int a = subset[size_t(i)];
      for (Eigen::Index j = 0; j < n; ++j) kkt(i, j) = fit.normal(a, subset[size_t(j)]);
      kkt(i, i) += lambda;
      kkt(i, n) = kkt(n, i) = 1.0;
      b[i] = fit.rhs[a] + lambda * fit.model_weights[size_t(a)] / model_sum;
    }
    b[n] = 1.0;
    const Eigen::VectorXd x = kkt.fullPivLu().solve(b);
    Eigen::Index most_negative = 0;
    if (x.head(n).minCoeff(&most_negative) >= 0.0 || n == 1) {
      Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(fit.joints.size()));
      for (Eigen::Index i = 0; i < n; ++i) w[subset[size_t(i)]] = x[i];
      residual = w.dot(fit.normal * w) - 2.0 * fit.rhs.dot(w) + fit.targets;
      return w;
    }
    subset.erase(subset.begin() + most_negative);
  }
}

/// The four joints of a vertex, and their weights, that skin it closest to the model: every
/// set of four candidates is fitted and the one with the least squared error kept.
std::vector<std::pair<int, float>> best_four(const VertexFit& fit) {
  const int n = static_cast<int>(fit.joints.size());
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_w;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      for (int c = b + 1; c < n; ++c)
        for (int d = c + 1; d < n; ++d) {
          double residual = 0.0;
          const Eigen::VectorXd w = constrained_weights(fit, {a, b, c, d}, residual);
          if (residual < best) best = residual, best_w = w;
        }
  std::vector<std::pair<int, float>> out;
  for (int i = 0; i < n; ++i)
    out.emplace_back(fit.joints[size_t(i)], static_cast<float>(best_w[i]));
  return out;
}

/// Refits the influences of every vertex that the model gives more than four joints (the
/// others are exact) so that the rig's linear blend skinning follows the model's own over
/// refit_poses: the best four joints and their weights.
void refit_weights(const HandModel& model, const Sequence& seq, SkinnedHandTrack& rig) {
  std::vector<Eigen::Index> cut;
  std::vector<VertexFit> fits;
  for (Eigen::Index v = 0; v < rig.rest_vertices.rows(); ++v) {
    std::vector<int> joints;
    for (int j = 0; j < model.weights.cols(); ++j)
      if (model.weights(v, j) > 0.0f) joints.push_back(j);
    if (joints.size() <= 4) continue;
    std::stable_sort(joints.begin(), joints.end(),
                     [&](int a, int b) { return model.weights(v, a) > model.weights(v, b); });
    if (joints.size() > size_t(kCandidates)) joints.resize(size_t(kCandidates));
    VertexFit fit;
    const auto n = static_cast<Eigen::Index>(joints.size());
    for (int j : joints) fit.model_weights.push_back(model.weights(v, j));
    fit.joints = std::move(joints);
    fit.normal = Eigen::MatrixXd::Zero(n, n);
    fit.rhs = Eigen::VectorXd::Zero(n);
    cut.push_back(v);
    fits.push_back(std::move(fit));
  }
  for (const HandPose& pose : refit_poses(model, seq)) {
    const PosedHand posed = pose_hand(model, pose);
    for (size_t c = 0; c < cut.size(); ++c) {
      VertexFit& fit = fits[c];
      const Vec3 x = rig.rest_vertices.row(cut[c]).transpose();
      Eigen::Matrix<double, 3, Eigen::Dynamic> A(3, static_cast<Eigen::Index>(fit.joints.size()));
      for (size_t i = 0; i < fit.joints.size(); ++i) {
        const Mat4& G = posed.transforms[size_t(fit.joints[i])];
        const Vec3 j = rig.rest_joints.row(fit.joints[i]).transpose();
        A.col(Eigen::Index(i)) =
            (G.topLeftCorner<3, 3>() * (x - j) + G.topRightCorner<3, 1>()).cast<double>();
      }
      const Eigen::Vector3d u = posed.verts.row(cut[c]).transpose().cast<double>();
      fit.normal += A.transpose() * A;
      fit.rhs += A.transpose() * u;
      fit.targets += u.squaredNorm();
    }
  }
  for (size_t c = 0; c < cut.size(); ++c) set_influences(best_four(fits[c]), cut[c], rig);
}

}  // namespace

SkinnedHandTrack hand_rig(const HandModel& model, const Sequence& seq, const std::string& name) {
  GEARS_CHECK(seq.has_hand_pose(), "hand_rig: the sequence has no hand pose (hand_orient, ",
              "hand_pose, hand_transl); a rig needs the hand's parameters, not its vertices");
  SkinnedHandTrack rig;
  rig.name = name;
  rig.side = seq.side;
  rig.betas = seq.hand_betas;
  rig.rest_vertices = shaped_vertices(model, seq.hand_betas);
  rig.faces = model.faces;
  rig.rest_joints = model.J_regressor * rig.rest_vertices;
  rig.parents.assign(model.parents.begin(), model.parents.end());
  for (int j = 0; j < kNumSkinJoints; ++j) rig.joint_names.emplace_back(kJointNames[size_t(j)]);
  four_influences(model.weights, rig);
  refit_weights(model, seq, rig);
  const auto T = seq.hand_pose.rows();
  rig.rotations.resize(T, 3 * kNumSkinJoints);
  rig.rotations.leftCols(3) = seq.hand_orient;
  rig.rotations.rightCols(3 * (kNumSkinJoints - 1)) = seq.hand_pose;
  rig.translation = seq.hand_transl;
  return rig;
}

namespace {

/// The wrist's orientation per frame from a rig's knuckles on the open hand of `side`, and how
/// far (m) the knuckles are from that hand's, turned, at worst.
struct PalmFit {
  Points orient;
  float worst = 0.0f;
};

PalmFit fit_palm(const GltfTask& read, const std::string& side) {
  const HandModel hand = load_hand_or_default("", side);
  const Eigen::VectorXf& betas = read.task.hand_betas;
  // The recorded shape, where it is the open hand's (a rig of another hand model records more
  // coefficients: its knuckles are then fitted with the open hand's mean shape).
  const Points rest =
      rest_skeleton(hand, betas.size() <= hand.num_betas() ? betas : Eigen::VectorXf());
  PalmFit fit;
  fit.orient.resize(read.rig_joints.rows(), 3);
  for (int t = 0; t < read.rig_joints.rows(); ++t) {
    const Points joints =
        Eigen::Map<const Points>(read.rig_joints.row(t).data(), kNumSkinJoints, 3);
    const Mat3d R = palm_rotation(joints, rest, t);
    fit.orient.row(t) = matrix_to_axis_angle(R).cast<float>().transpose();
    for (int k : kKnuckleJoints)
      fit.worst = std::max(fit.worst, (R.cast<float>() * (rest.row(k) - rest.row(0)).transpose() -
                                       (joints.row(k) - joints.row(0)).transpose())
                                          .norm());
  }
  return fit;
}

}  // namespace

Sequence task_from_gltf(const std::string& path, const GltfTaskOptions& options) {
  const GltfTask read = read_gltf_task(path, options);
  Sequence task = read.task;
  if (read.rig_joints.rows() == 0) return task;
  PalmFit fit = fit_palm(read, task.side);
  if (!read.side_known) {
    // Nothing says which hand it is (a tool dropped gears' records): a right hand's knuckles
    // are a left hand's mirrored, which no turn undoes, so the side that fits is the side.
    const std::string other = task.side == "right" ? "left" : "right";
    PalmFit mirrored = fit_palm(read, other);
    if (mirrored.worst < fit.worst) {
      std::swap(fit, mirrored);
      task.side = other;
    }
    log_info(path + ": no side recorded; the rig's knuckles fit a " + task.side + " hand (" +
             fixed(1e3 * fit.worst, 1) + " mm at worst, " + fixed(1e3 * mirrored.worst, 1) +
             " mm for the other); --side says otherwise");
  }
  task.wrist_orient = fit.orient;
  if (fit.worst > 0.01f)
    log_warn(path + ": the rig's knuckles are up to " + fixed(1e3 * fit.worst, 1) +
             " mm from the open hand's (a " + task.side +
             " hand); is --side right? The wrist's orientation is their best fit");
  return task;
}

float rig_deviation(const SkinnedHandTrack& rig, const MatrixXfR& verts) {
  const auto V = rig.rest_vertices.rows();
  GEARS_CHECK(verts.rows() == rig.num_frames() && verts.cols() == 3 * V,
              "rig_deviation: ", verts.rows(), " by ", verts.cols(), " vertices for a rig of ",
              rig.num_frames(), " frames and ", V, " vertices");
  float worst = 0.0f;
  for (int t = 0; t < rig.num_frames(); ++t) {
    const Points model = Eigen::Map<const Points>(verts.row(t).data(), V, 3);
    worst = std::max(worst, (rig.skin(t) - model).rowwise().norm().maxCoeff());
  }
  return worst;
}

}  // namespace gears
