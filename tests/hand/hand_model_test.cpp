/// @file
/// @brief HandModel: file round trip, float64 input, validation messages, mirroring.
#include "gears/hand/hand_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/npz.hpp"
#include "test_hand.hpp"

namespace gears {
namespace {

void expect_same(const HandModel& a, const HandModel& b) {
  EXPECT_EQ(a.v_template, b.v_template);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.J_regressor, b.J_regressor);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.posedirs, b.posedirs);
  EXPECT_EQ(a.shapedirs, b.shapedirs);
  EXPECT_EQ(a.parents, b.parents);
  EXPECT_EQ(a.tip_vertex_ids, b.tip_vertex_ids);
  EXPECT_EQ(a.joint_limits, b.joint_limits);
  EXPECT_EQ(a.hands_components, b.hands_components);
  EXPECT_EQ(a.hands_mean, b.hands_mean);
  EXPECT_EQ(a.side, b.side);
}

HandTheta random_theta(std::mt19937& rng, float scale) {
  std::normal_distribution<float> n(0.0f, scale);
  HandTheta t;
  for (int i = 0; i < t.size(); ++i) t.data()[i] = n(rng);
  return t;
}

TEST(HandModel, SaveLoadRoundTrip) {
  const HandModel m = test::make_test_hand();
  const std::string path = test::temp_path("fixture.npz");
  m.save(path);
  const HandModel back = HandModel::load(path);
  expect_same(m, back);
  // Keys and shapes follow DESIGN §4.
  const Npz npz = Npz::load(path);
  EXPECT_EQ(npz.shape("posedirs"), (std::vector<int64_t>{m.num_verts(), 3, 135}));
  EXPECT_EQ(npz.shape("shapedirs"), (std::vector<int64_t>{m.num_verts(), 3, 2}));
  EXPECT_EQ(npz.shape("kintree_table"), (std::vector<int64_t>{2, 16}));
  EXPECT_EQ(npz.array("kintree_table").dtype, DType::kInt64);
  EXPECT_EQ(npz.shape("joint_limits"), (std::vector<int64_t>{15, 3, 2}));
  EXPECT_EQ(npz.array("f").dtype, DType::kInt32);
  EXPECT_EQ(npz.str("side"), "right");
}

TEST(HandModel, LoadsFloat64AndManoRootParent) {
  // A converted MANO file: float64 arrays, uint32-max root parent, no limits, no tips key
  // is refused for a non-MANO vertex count.
  const HandModel m = test::make_test_hand();
  const std::string path = test::temp_path("fixture64.npz");
  m.save(path);
  Npz npz = Npz::load(path);
  const Eigen::MatrixXd jr = m.J_regressor.cast<double>();
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jr_rm = jr;
  npz.set("J_regressor", NpyArray::make<double>(jr_rm.data(), {16, m.num_verts()}));
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sd =
      m.shapedirs.cast<double>();
  npz.set("shapedirs", NpyArray::make<double>(sd.data(), {m.num_verts(), 3, 2}));
  std::vector<int64_t> kin(32);
  for (int k = 0; k < 16; ++k) {
    kin[k] = k == 0 ? 4294967295LL : kJointParents[k];
    kin[16 + k] = k;
  }
  npz.set_int("kintree_table", kin, {2, 16});
  npz.remove("joint_limits");
  npz.save(path);
  const HandModel back = HandModel::load(path);
  EXPECT_TRUE(back.J_regressor.isApprox(m.J_regressor, 1e-7f));
  EXPECT_TRUE(back.shapedirs.isApprox(m.shapedirs, 1e-7f));
  EXPECT_EQ(back.parents[0], -1);
  EXPECT_FALSE(back.has_joint_limits());

  npz.remove("tip_vertex_ids");
  npz.save(path);
  try {
    HandModel::load(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tip_vertex_ids"), std::string::npos) << e.what();
  }
}

TEST(HandModel, ValidateNamesTheKey) {
  HandModel m = test::make_test_hand();
  m.parents[5] = 0;
  try {
    m.validate("x.npz");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("kintree_table"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x.npz"), std::string::npos) << e.what();
  }
  m = test::make_test_hand();
  m.weights(3, 0) += 0.5f;
  EXPECT_THROW(m.validate("x"), Error);
  m = test::make_test_hand();
  m.posedirs.conservativeResize(m.posedirs.rows(), 134);
  EXPECT_THROW(m.validate("x"), Error);
  m = test::make_test_hand();
  m.faces(0, 0) = m.num_verts();
  EXPECT_THROW(m.validate("x"), Error);
}

TEST(HandModel, MirrorTwiceIsIdentity) {
  const HandModel m = test::make_test_hand();
  const HandModel l = m.mirrored();
  EXPECT_EQ(l.side, "left");
  EXPECT_FALSE(l.v_template.isApprox(m.v_template));
  expect_same(l.mirrored(), m);
}

TEST(HandModel, MirroredPoseIsMirroredMesh) {
  // Posing the mirrored hand with the mirrored parameters (axis-angle (x,−y,−z), translation
  // (−x,y,z)) gives the mirror image of the posed right hand: this checks the pose blend
  // shape signs derived for R → M R M.
  const HandModel right = test::make_test_hand();
  const HandModel left = right.mirrored();
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    HandPose p;
    p.betas = Eigen::Vector2f(0.7f, -1.1f);
    p.theta = random_theta(rng, 0.6f);
    p.transl = Vec3(0.1f, -0.2f, 0.3f);
    HandPose q = p;
    q.theta.col(1) *= -1.0f;
    q.theta.col(2) *= -1.0f;
    q.transl.x() *= -1.0f;
    const PosedHand a = pose_hand(right, p);
    const PosedHand b = pose_hand(left, q);
    Points a_m = a.verts;
    a_m.col(0) *= -1.0f;
    EXPECT_LT((a_m - b.verts).cwiseAbs().maxCoeff(), 1e-6f);
    Points j_m = a.joints;
    j_m.col(0) *= -1.0f;
    EXPECT_LT((j_m - b.joints).cwiseAbs().maxCoeff(), 1e-6f);
  }
  // Faces are reversed: the mirrored mesh's normals are the mirror of the original normals.
  const Points& v = right.v_template;
  const Points& w = left.v_template;
  for (int f = 0; f < 10; ++f) {
    const auto n = [](const Points& x, const Faces& F, int i) {
      return Vec3((x.row(F(i, 1)) - x.row(F(i, 0))).cross(x.row(F(i, 2)) - x.row(F(i, 0))));
    };
    Vec3 a = n(v, right.faces, f);
    a.x() *= -1.0f;
    EXPECT_TRUE(a.isApprox(n(w, left.faces, f), 1e-5f));
  }
}

TEST(HandModel, MirroredLimitsAndPca) {
  const HandModel right = test::make_test_hand();
  const HandModel left = right.mirrored();
  // A pose within the right limits mirrors to a pose within the left limits.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 45; ++i) {
    const float lo = right.joint_limits(i, 0), hi = right.joint_limits(i, 1);
    const float x = lo + (hi - lo) * u(rng);
    const float xm = (i % 3 == 0) ? x : -x;
    EXPECT_GE(xm, left.joint_limits(i, 0));
    EXPECT_LE(xm, left.joint_limits(i, 1));
  }
  // PCA: the mirrored basis decodes coefficients to the mirrored pose.
  Eigen::VectorXf c(right.hands_components.rows());
  for (int i = 0; i < c.size(); ++i) c[i] = u(rng) - 0.5f;
  const Eigen::VectorXf pr = right.hands_components.transpose() * c + right.hands_mean;
  const Eigen::VectorXf pl = left.hands_components.transpose() * c + left.hands_mean;
  for (int d = 0; d < 45; ++d) EXPECT_FLOAT_EQ(pl[d], d % 3 == 0 ? pr[d] : -pr[d]);
}

TEST(HandModel, OpenHandLoadsAndMirrors) {
  const HandModel* open = test::open_right_hand();
  if (!open) GTEST_SKIP() << "assets/hands/open_right.npz not generated yet";
  EXPECT_EQ(open->side, "right");
  expect_same(open->mirrored().mirrored(), *open);
  const std::string left_path = std::string(GEARS_SOURCE_DIR) + "/assets/hands/open_left.npz";
  if (std::filesystem::exists(left_path)) {
    const HandModel left = HandModel::load(left_path);
    const HandModel mirrored = open->mirrored();
    EXPECT_EQ(left.side, "left");
    EXPECT_TRUE(left.v_template.isApprox(mirrored.v_template, 1e-6f));
    EXPECT_EQ(left.faces, mirrored.faces);
  }
}

}  // namespace
}  // namespace gears
