/// @file
/// @brief tools/grab_to_gears.py round trip: small files in GRAB's layout (pickled dicts,
/// 120 fps, contact labels) → a gears dataset whose clips hold the known parameters at 30 fps,
/// joints equal to our C++ posing, left hands mirrored into right ones, splits as GEARS/TOCH.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "data/sequence_test_util.hpp"
#include "gears/core/joints.hpp"
#include "gears/data/dataset.hpp"
#include "gears/data/mirror.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/npz.hpp"
#include "hand/test_hand.hpp"

namespace fs = std::filesystem;
using namespace gears;

namespace {

constexpr int kRawFrames = 48;  // 120 fps → 12 frames at 30 fps

/// Writes GRAB-layout files from raw arrays with numpy (our npz writer has no pickled dicts).
const char* kMakeGrab = R"PY(
import sys, numpy as np
raw = dict(np.load(sys.argv[1]))
def hand(p):
    return {'params': {'global_orient': raw[p + '_orient'], 'hand_pose': raw[p + '_pose'][:, :24],
                       'fullpose': raw[p + '_pose'], 'transl': raw[p + '_transl']},
            'vtemp': 'tools/subject_meshes/male/s1_%shand.ply' % p}
T = raw['obj_transl'].shape[0]
for out, name in zip(sys.argv[2::2], sys.argv[3::2]):
    np.savez(out, gender='male', sbj_id='s1', obj_name=name, motion_intent='lift',
             framerate=120.0, n_frames=T, n_comps=24, rhand=hand('r'), lhand=hand('l'),
             object={'params': {'transl': raw['obj_transl'], 'global_orient': raw['obj_orient']},
                     'object_mesh': 'tools/object_meshes/contact_meshes/%s.ply' % name},
             contact={'object': raw['contact'], 'body': np.zeros((T, 4), np.int32)},
             table={'params': {}})
)PY";

int run(const std::string& cmd) {
  return std::system(cmd.c_str());
}

Points pose_joints(const HandModel& m, const Eigen::VectorXf& betas, const MatrixXfR& orient,
                   const MatrixXfR& pose, const MatrixXfR& transl, int t) {
  return test::pose_params(m, betas, orient.row(t).transpose(), pose.row(t).transpose(),
                           transl.row(t).transpose())
      .joints;
}

}  // namespace

TEST(GrabImport, RoundTripOfKnownParameters) {
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const fs::path root = fs::path(GEARS_BINARY_DIR) / "tmp_data_tests" / "grab";
  fs::remove_all(root);
  fs::create_directories(root / "grab" / "s1");
  fs::create_directories(root / "grab" / "s2");
  fs::create_directories(root / "tools/object_meshes/contact_meshes");

  // The fixture hand has random pose blend shapes and two shape components: it checks the
  // importer's numpy skinning against pose_hand in full.
  const HandModel right = test::make_test_hand(3);
  const HandModel left = right.mirrored();
  right.save((root / "right.npz").string());
  const TriangleMesh box = test::resting_box(Vec3(0.08f, 0.05f, 0.03f));
  for (const char* n : {"mug", "cubesmall"})
    write_mesh((root / "tools/object_meshes/contact_meshes" / (std::string(n) + ".ply")).string(),
               box.vertices, box.faces);

  // Known motion: smooth random-ish parameters per raw frame.
  const int T = kRawFrames;
  MatrixXfR ro(T, 3), lo(T, 3), rp(T, 45), lp(T, 45), rt(T, 3), lt(T, 3), ot(T, 3), oo(T, 3);
  for (int t = 0; t < T; ++t) {
    const float u = static_cast<float>(t) / T;
    ro.row(t) << 0.3f + u, -0.5f * u, 0.2f;
    lo.row(t) << -0.2f, 0.4f * u, 0.9f - u;
    for (int i = 0; i < 45; ++i) {
      rp(t, i) = 0.3f * std::sin(0.7f * i + 3 * u);
      lp(t, i) = 0.25f * std::cos(0.5f * i - 2 * u);
    }
    rt.row(t) << 0.1f * u, 0.2f, 0.8f + 0.05f * u;
    lt.row(t) << -0.3f, 0.1f * u, 0.85f;
    ot.row(t) << 0.05f * u, 0.1f, 0.75f + 0.1f * u;
    oo.row(t) << 0.1f * u, 0.2f, -0.3f * u;
  }
  // Contact: the right hand (R_Index1 = 41) touches in raw frames 0–23, the left (L_Thumb2 =
  // 39) in 24–47; a thigh (3) touches throughout and must be ignored.
  Eigen::Matrix<int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> contact =
      Eigen::Matrix<int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(T, 6);
  for (int t = 0; t < T; ++t) {
    contact(t, t < 24 ? 0 : 1) = t < 24 ? 41 : 39;
    contact(t, 5) = 3;
  }
  Npz raw;
  raw.set("r_orient", ro);
  raw.set("l_orient", lo);
  raw.set("r_pose", rp);
  raw.set("l_pose", lp);
  raw.set("r_transl", rt);
  raw.set("l_transl", lt);
  raw.set("obj_transl", ot);
  raw.set("obj_orient", oo);
  raw.set("contact", NpyArray::make(contact.data(), {T, 6}));
  raw.save((root / "raw.npz").string());
  std::ofstream((root / "make_grab.py").string()) << kMakeGrab;
  ASSERT_EQ(run("/usr/bin/python3 " + (root / "make_grab.py").string() + " " +
                (root / "raw.npz").string() + " " + (root / "grab/s1/mug_lift.npz").string() +
                " mug " + (root / "grab/s2/cubesmall_lift.npz").string() + " cubesmall"),
            0);

  const fs::path out = root / "out";
  ASSERT_EQ(
      run("/usr/bin/python3 " + std::string(GEARS_SOURCE_DIR) + "/tools/grab_to_gears.py --grab " +
          (root / "grab").string() + " --hand " + (root / "right.npz").string() + " -o " +
          out.string() + " --min-frames 4 > /dev/null"),
      0);

  const Dataset d = Dataset::open(out.string());
  EXPECT_TRUE(d.complete());
  EXPECT_EQ(d.num_shards(), 2);  // one per subject
  EXPECT_EQ(d.object("mug").split, "test");
  EXPECT_EQ(d.object("cubesmall").split, "train");
  ASSERT_EQ(d.size(), 4);  // per file: a right clip and a mirrored left clip

  const Eigen::VectorXf betas = Eigen::VectorXf::Zero(right.num_betas());
  int seen_right = 0, seen_left = 0;
  for (int i = 0; i < d.size(); ++i) {
    const Sequence s = d.read(i);
    EXPECT_EQ(s.side, "right");
    EXPECT_DOUBLE_EQ(s.fps, 30.0);
    ASSERT_EQ(s.num_frames(), 6);
    const bool from_left = s.obj_mesh.find(".mirror.obj") != std::string::npos;
    // Raw frames of the clip: the right clip is 0, 4, …, 20 (the left hand is off the object
    // there), the left clip 24, …, 44.
    const int first = from_left ? 24 : 0;
    for (int f = 0; f < 6; ++f) {
      const int t = first + 4 * f;
      if (!from_left) {
        ++seen_right;
        EXPECT_LT((s.hand_pose.row(f) - rp.row(t)).cwiseAbs().maxCoeff(), 1e-6);
        EXPECT_LT((s.hand_orient.row(f) - ro.row(t)).cwiseAbs().maxCoeff(), 1e-6);
        EXPECT_LT((s.hand_transl.row(f) - rt.row(t)).cwiseAbs().maxCoeff(), 1e-6);
        EXPECT_LT((s.obj_transl.row(f) - ot.row(t)).cwiseAbs().maxCoeff(), 1e-6);
        const Points j = pose_joints(right, betas, ro, rp, rt, t);
        EXPECT_LT((s.joints_at(f) - j).cwiseAbs().maxCoeff(), 2e-5) << "frame " << f;
      } else {
        ++seen_left;
        // The left hand posed with the left model, mirrored, is the stored right clip…
        const Points jl = pose_joints(left, betas, lo, lp, lt, t);
        EXPECT_LT((s.joints_at(f) - mirror_points(jl)).cwiseAbs().maxCoeff(), 2e-5);
        // …and posing the stored (mirrored) parameters with the right model gives it too.
        const Points jr =
            pose_joints(right, s.hand_betas, s.hand_orient, s.hand_pose, s.hand_transl, f);
        EXPECT_LT((s.joints_at(f) - jr).cwiseAbs().maxCoeff(), 2e-5);
        EXPECT_LT((s.obj_transl.row(f) - mirror_points(Points(ot.row(t)))).cwiseAbs().maxCoeff(),
                  1e-6);
        EXPECT_LT(
            (s.obj_orient.row(f) - mirror_axis_angles(Points(oo.row(t)))).cwiseAbs().maxCoeff(),
            1e-6);
      }
      EXPECT_LT((s.wrist_pos.row(f) - s.joints_at(f).row(0)).norm(), 1e-6);
    }
    // The mirrored mesh is the mirror of the object's mesh.
    const MeshData m = read_mesh(d.mesh_path(i));
    const TriangleMesh expect = from_left ? mirror_mesh(box) : box;
    const TriangleMesh got(m.vertices, m.faces);
    EXPECT_TRUE(got.bounding_box().isApprox(expect.bounding_box(), 1e-6f));
    EXPECT_NEAR(got.volume(), expect.volume(), 1e-9);  // outward after mirroring too
  }
  EXPECT_EQ(seen_right, 12);
  EXPECT_EQ(seen_left, 12);

  // Bad input stops it with a message naming what is wrong, before (or without) a dataset.json:
  // a right hand given as the left one (its clips would pose 35 cm off their joints), and a
  // sequence file without its contact labels.
  const std::string tool = "/usr/bin/python3 " + std::string(GEARS_SOURCE_DIR) +
                           "/tools/grab_to_gears.py --hand " + (root / "right.npz").string();
  const std::string err = (root / "err.txt").string();
  auto message = [&] {
    std::ifstream in(err);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_NE(run(tool + " --grab " + (root / "grab").string() + " --left-hand " +
                (root / "right.npz").string() + " -o " + (root / "bad1").string() + " 2> " + err),
            0);
  EXPECT_NE(message().find("--left-hand must be a left hand, got right"), std::string::npos)
      << message();
  EXPECT_FALSE(fs::exists(root / "bad1"));  // refused before writing anything
  std::ofstream((root / "drop.py").string())
      << "import sys, numpy as np\n"
         "z = dict(np.load(sys.argv[1], allow_pickle=True))\n"
         "del z['contact']\n"
         "np.savez(sys.argv[2], **z)\n";
  fs::create_directories(root / "nocontact" / "s1");
  ASSERT_EQ(run("/usr/bin/python3 " + (root / "drop.py").string() + " " +
                (root / "grab/s1/mug_lift.npz").string() + " " +
                (root / "nocontact/s1/mug_lift.npz").string()),
            0);
  EXPECT_NE(run(tool + " --grab " + (root / "nocontact").string() + " -o " +
                (root / "bad2").string() + " 2> " + err),
            0);
  EXPECT_NE(message().find("mug_lift.npz: no key 'contact'"), std::string::npos) << message();
  EXPECT_FALSE(fs::exists(root / "bad2" / "dataset.json"));
}
