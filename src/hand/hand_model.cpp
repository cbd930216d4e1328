/// @file
/// @brief HandModel: loading and saving the MANO-layout hand file, validation, mirroring.
#include "gears/hand/hand_model.hpp"

#include <cmath>

#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/paths.hpp"
#include "gears/io/npz.hpp"

namespace gears {

namespace {

/// MANO's pose feature of one joint is (R − I) flattened row-major. Under R → M R M with
/// M = diag(−1, 1, 1), element (i, j) is multiplied by m_i m_j: a sign, no permutation.
constexpr std::array<float, 9> kMirrorFeatureSign = {1, -1, -1, -1, 1, 1, -1, 1, 1};
/// Per axis-angle component: M R(a) M = R(det(M) · M a) = R((x, −y, −z)).
constexpr std::array<float, 3> kMirrorAxisAngleSign = {1, -1, -1};
/// x → −x on a 3-vector component.
constexpr std::array<float, 3> kMirrorPointSign = {-1, 1, 1};

bool all_finite(const MatrixXfR& m) {
  return m.allFinite();
}

/// MANO's fingertip vertices (thumb, index, middle, ring, pinky), used when a 778-vertex file
/// lacks tip_vertex_ids.
constexpr std::array<int, kNumFingers> kManoTipVertexIds = {744, 320, 443, 554, 671};

/// A (V,3,K) array as a 3V by K matrix (row 3v+c): the same bytes in C order.
MatrixXfR blend_shapes(const Npz& npz, const std::string& key, int V, int64_t K) {
  npz.check_shape(key, {V, 3, K});
  const MatrixXfR flat = npz.matrix(key);
  const int64_t cols = npz.shape(key)[2];
  return Eigen::Map<const MatrixXfR>(flat.data(), 3 * V, cols);
}

}  // namespace

HandModel HandModel::load(const std::string& path) {
  const Npz npz = Npz::load(path);
  HandModel m;
  m.v_template = npz.points("v_template");
  const int V = m.num_verts();
  m.faces = npz.faces("f");
  // Converted MANO files may hold float64 or sparse-densified arrays: matrix() converts.
  m.J_regressor = npz.matrix("J_regressor", kNumSkinJoints, V);
  m.weights = npz.matrix("weights", V, kNumSkinJoints);
  m.posedirs = blend_shapes(npz, "posedirs", V, 9 * (kNumSkinJoints - 1));
  m.shapedirs = blend_shapes(npz, "shapedirs", V, -1);

  npz.check_shape("kintree_table", {2, kNumSkinJoints});
  const std::vector<double> kin = npz.array("kintree_table").to_double();
  for (int k = 0; k < kNumSkinJoints; ++k) {
    // MANO stores the root's parent as uint32 max (4294967295): anything out of range is none.
    const double p = kin[k];
    m.parents[k] = (p >= 0 && p < kNumSkinJoints && k > 0) ? static_cast<int>(p) : -1;
  }

  if (npz.has("tip_vertex_ids")) {
    const Eigen::VectorXi tips = npz.ivector("tip_vertex_ids", kNumFingers);
    for (int i = 0; i < kNumFingers; ++i) m.tip_vertex_ids[i] = tips[i];
  } else {
    GEARS_CHECK(V == 778, path,
                ": key 'tip_vertex_ids' is missing and the hand is not MANO's 778-vertex mesh; "
                "add the 5 fingertip vertex ids (thumb, index, middle, ring, pinky)");
    m.tip_vertex_ids = kManoTipVertexIds;
  }
  if (npz.has("joint_limits")) {
    npz.check_shape("joint_limits", {kNumSkinJoints - 1, 3, 2});
    const MatrixXfR lim = npz.matrix("joint_limits");
    m.joint_limits = Eigen::Map<const MatrixXfR>(lim.data(), 45, 2);
  }
  if (npz.has("hands_components")) {
    m.hands_components = npz.matrix("hands_components", -1, 45);
    m.hands_mean = npz.has("hands_mean") ? npz.vector("hands_mean", 45) : Eigen::VectorXf::Zero(45);
  }
  if (npz.has("side")) {
    m.side = npz.str("side");
  } else {
    log_warn(path + ": no key 'side'; assuming a right hand");
    m.side = "right";
  }
  m.validate(path);
  return m;
}

void HandModel::save(const std::string& path) const {
  validate(path);
  const int V = num_verts();
  Npz npz;
  npz.set("v_template", v_template);
  npz.set("f", faces);
  npz.set("J_regressor", J_regressor);
  npz.set("weights", weights);
  npz.set("posedirs", posedirs, {V, 3, posedirs.cols()});
  npz.set("shapedirs", shapedirs, {V, 3, shapedirs.cols()});
  std::vector<int64_t> kin(2 * kNumSkinJoints);
  for (int k = 0; k < kNumSkinJoints; ++k) {
    kin[k] = parents[k];
    kin[kNumSkinJoints + k] = k;
  }
  npz.set_int("kintree_table", kin, {2, kNumSkinJoints});
  if (has_pca()) {
    npz.set("hands_components", hands_components);
    npz.set("hands_mean", hands_mean);
  }
  Eigen::VectorXi tips(kNumFingers);
  for (int i = 0; i < kNumFingers; ++i) tips[i] = tip_vertex_ids[i];
  npz.set_int("tip_vertex_ids", tips);
  if (has_joint_limits()) npz.set("joint_limits", joint_limits, {kNumSkinJoints - 1, 3, 2});
  npz.set_string("side", side);
  npz.save(path);
}

void HandModel::validate(const std::string& where) const {
  const int V = num_verts();
  GEARS_CHECK(V > 0, where, ": key 'v_template' is empty; a hand needs vertices");
  GEARS_CHECK(v_template.allFinite(), where, ": key 'v_template' holds NaN or inf");
  GEARS_CHECK(faces.rows() > 0, where, ": key 'f' is empty; a hand needs faces");
  GEARS_CHECK(faces.minCoeff() >= 0 && faces.maxCoeff() < V, where,
              ": key 'f' indexes vertices outside [0, ", V, ")");
  GEARS_CHECK(J_regressor.rows() == kNumSkinJoints && J_regressor.cols() == V, where,
              ": key 'J_regressor' has shape (", J_regressor.rows(), ",", J_regressor.cols(),
              "), expected (16,", V, ")");
  GEARS_CHECK(all_finite(J_regressor), where, ": key 'J_regressor' holds NaN or inf");
  GEARS_CHECK(weights.rows() == V && weights.cols() == kNumSkinJoints, where,
              ": key 'weights' has shape (", weights.rows(), ",", weights.cols(), "), expected (",
              V, ",16)");
  GEARS_CHECK(all_finite(weights), where, ": key 'weights' holds NaN or inf");
  for (int v = 0; v < V; ++v) {
    const float s = weights.row(v).sum();
    GEARS_CHECK(std::abs(s - 1.0f) < 1e-3f, where, ": key 'weights' row ", v, " sums to ", s,
                ", expected 1 (skinning weights must be normalised)");
  }
  GEARS_CHECK(posedirs.rows() == 3 * V && posedirs.cols() == 9 * (kNumSkinJoints - 1), where,
              ": key 'posedirs' has ", posedirs.rows() / 3, "x3x", posedirs.cols(), ", expected (",
              V, ",3,135)");
  GEARS_CHECK(all_finite(posedirs), where, ": key 'posedirs' holds NaN or inf");
  GEARS_CHECK(shapedirs.rows() == 3 * V, where, ": key 'shapedirs' has ", shapedirs.rows() / 3,
              " vertices, expected ", V);
  GEARS_CHECK(all_finite(shapedirs), where, ": key 'shapedirs' holds NaN or inf");
  for (int k = 0; k < kNumSkinJoints; ++k)
    GEARS_CHECK(parents[k] == kJointParents[k], where, ": key 'kintree_table' gives joint ", k,
                " the parent ", parents[k], ", expected ", kJointParents[k],
                " (gears needs MANO's joint order, DESIGN §3)");
  for (int i = 0; i < kNumFingers; ++i)
    GEARS_CHECK(tip_vertex_ids[i] >= 0 && tip_vertex_ids[i] < V, where,
                ": key 'tip_vertex_ids' entry ", i, " = ", tip_vertex_ids[i], " is outside [0, ", V,
                ")");
  if (has_joint_limits()) {
    GEARS_CHECK(joint_limits.rows() == 45 && joint_limits.cols() == 2, where,
                ": key 'joint_limits' must be (15,3,2)");
    for (int r = 0; r < 45; ++r)
      GEARS_CHECK(joint_limits(r, 0) <= joint_limits(r, 1), where, ": key 'joint_limits' joint ",
                  r / 3 + 1, " axis ", r % 3, " has min > max");
  }
  if (has_pca()) {
    GEARS_CHECK(hands_components.cols() == 45 && hands_components.rows() >= 1 &&
                    hands_components.rows() <= 45,
                where, ": key 'hands_components' must be (N,45) with N <= 45");
    GEARS_CHECK(hands_mean.size() == 45, where, ": key 'hands_mean' must have 45 entries, has ",
                hands_mean.size());
  }
  GEARS_CHECK(side == "right" || side == "left", where, ": key 'side' is '", side,
              "', expected 'right' or 'left'");
}

HandModel HandModel::mirrored() const {
  HandModel m = *this;
  const int V = num_verts();
  m.v_template.col(0) *= -1.0f;
  for (int v = 0; v < V; ++v) {
    for (int c = 0; c < 3; ++c) {
      const int row = 3 * v + c;
      m.shapedirs.row(row) *= kMirrorPointSign[c];
      // Mirrored offset under mirrored pose = M · offset under the original pose, and each
      // pose feature flips by m_i m_j (see kMirrorFeatureSign).
      for (int p = 0; p < m.posedirs.cols(); ++p)
        m.posedirs(row, p) *= kMirrorPointSign[c] * kMirrorFeatureSign[p % 9];
    }
  }
  m.faces.col(1).swap(m.faces.col(2));  // mirroring flips orientation; keep normals outward
  if (has_joint_limits()) {
    for (int r = 0; r < 45; ++r) {
      if (kMirrorAxisAngleSign[r % 3] < 0) {
        const float lo = joint_limits(r, 0), hi = joint_limits(r, 1);
        m.joint_limits(r, 0) = -hi;
        m.joint_limits(r, 1) = -lo;
      }
    }
  }
  if (has_pca()) {
    for (int d = 0; d < 45; ++d) {
      m.hands_components.col(d) *= kMirrorAxisAngleSign[d % 3];
      m.hands_mean[d] *= kMirrorAxisAngleSign[d % 3];
    }
  }
  m.side = side == "right" ? "left" : "right";
  return m;
}

HandModel load_hand(const std::string& path, const std::string& side) {
  GEARS_CHECK(side == "right" || side == "left", "hand side '", side,
              "' is neither 'right' nor 'left'");
  HandModel m = HandModel::load(path.empty() ? asset_path("hands/open_" + side + ".npz") : path);
  if (m.side != side) m = m.mirrored();
  return m;
}

}  // namespace gears
