/// @file
/// @brief make-data and the dataset loader: byte-identical for a seed, resume after a kill
/// loses nothing, sharded jobs merge to the single-run bytes, splits are disjoint by object,
/// static grasp files round-trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "data/sequence_test_util.hpp"
#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/dataset.hpp"
#include "gears/data/grasp_quality.hpp"
#include "gears/data/grasp_transfer.hpp"
#include "gears/data/make_data.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/io/json.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/sequence_io.hpp"

namespace fs = std::filesystem;
using namespace gears;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::path(GEARS_BINARY_DIR) / "tmp_data_tests" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

const std::string& hand_file() {
  static const std::string p = [] {
    const fs::path d = fs::path(GEARS_BINARY_DIR) / "tmp_data_tests";
    fs::create_directories(d);
    const std::string f = (d / "right_hand.npz").string();
    test::closed_right_hand().save(f);
    return f;
  }();
  return p;
}

/// Cheap grasps: the hand over the object's top, turned about z per grasp.
std::vector<StaticGrasp> grasps_from_above(const HandModel& hand, const TriangleMesh& object,
                                           const std::string& name, int count, uint64_t seed,
                                           GraspSynthesisStats* stats) {
  std::vector<StaticGrasp> out;
  for (int i = 0; i < count; ++i) {
    const double yaw = 0.7 * i + 0.001 * static_cast<double>(seed % 1000);
    const Mat3d R = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix() *
                    Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitX()).toRotationMatrix();
    StaticGrasp g =
        test::grasp_from_above(hand, object, 0.003f, matrix_to_axis_angle(R).cast<float>());
    g.object = name;
    g.penetration_depth = 0.001f * static_cast<float>(i);
    g.intersection_volume = 1e-7f * static_cast<float>(i);
    g.contact_fingers = kThumbBit | kIndexBit | kMiddleBit;
    g.type = i % 2 ? "precision" : "power";
    out.push_back(g);
  }
  if (stats) stats->tried += 2 * count;
  return out;
}

MakeDataOptions small_options(const fs::path& out) {
  MakeDataOptions o;
  o.output = out.string();
  o.num_objects = 4;
  o.grasps_per_object = 2;
  o.seed = 17;
  o.hand = hand_file();
  o.object_resolution = 20;
  o.objects_per_shard = 1;
  o.progress = false;
  o.sequence.approach_frames = 8;
  o.sequence.carry_frames = 4;
  o.grasp_source = grasps_from_above;
  return o;
}

/// Relative path → bytes of every file under `dir`.
std::map<std::string, std::string> folder_bytes(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path(), std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    out[fs::relative(e.path(), dir).generic_string()] = s.str();
  }
  return out;
}

void expect_same_folders(const fs::path& a, const fs::path& b) {
  const auto fa = folder_bytes(a), fb = folder_bytes(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [k, v] : fa) {
    auto it = fb.find(k);
    ASSERT_TRUE(it != fb.end()) << k << " missing";
    EXPECT_TRUE(it->second == v) << k << " differs";
  }
}

struct Killed : std::runtime_error {
  Killed() : std::runtime_error("killed") {}
};

}  // namespace

TEST(DatasetMake, SameSeedGivesByteIdenticalFoldersAndOtherSeedsDiffer) {
  const fs::path a = temp_dir("same_a"), b = temp_dir("same_b"), c = temp_dir("same_c");
  const MakeDataSummary s = make_data(small_options(a));
  EXPECT_EQ(s.objects, 4);
  EXPECT_EQ(s.attempted, 8);
  EXPECT_GT(s.accepted, 0);
  make_data(small_options(b));
  expect_same_folders(a, b);
  MakeDataOptions oc = small_options(c);
  oc.seed = 18;
  make_data(oc);
  EXPECT_NE(folder_bytes(a)["dataset.json"], folder_bytes(c)["dataset.json"]);
}

TEST(DatasetMake, OnlyTheTestSplitMakesTheFullRunsTestClips) {
  // --splits test: the test objects alone, their clips byte for byte a full run's.
  const fs::path full = temp_dir("splits_full"), part = temp_dir("splits_part");
  MakeDataOptions o = small_options(full);
  o.num_objects = 6;
  o.objects_per_shard = 2;
  make_data(o);
  o.output = part.string();
  o.only_splits = {"test"};
  make_data(o);
  const Dataset a = Dataset::open(full.string()), b = Dataset::open(part.string());
  ASSERT_TRUE(b.complete());
  EXPECT_TRUE(b.sequences("train").empty());
  EXPECT_TRUE(b.sequences("val").empty());
  ASSERT_FALSE(a.sequences("test").empty());
  ASSERT_EQ(a.sequences("test").size(), b.sequences("test").size());
  const auto bytes_a = folder_bytes(full), bytes_b = folder_bytes(part);
  for (int id : b.sequences("test")) {
    const std::string f = b.entry(id).file;
    ASSERT_TRUE(bytes_a.count(f)) << f << " is not a file of the full run";
    EXPECT_TRUE(bytes_a.at(f) == bytes_b.at(f)) << f << " differs";
  }
  for (const DatasetObject& obj : b.objects()) EXPECT_EQ(obj.split, "test") << obj.name;
  // The choice is recorded with the generator settings, which a resume compares.
  EXPECT_EQ(load_json((part / "dataset.json").string())["generator"]["settings"]["only_splits"],
            nlohmann::json::array({"test"}));
  // A split that does not exist is refused, naming it.
  o.output = temp_dir("splits_bad").string();
  o.only_splits = {"tset"};
  try {
    make_data(o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'tset'"), std::string::npos) << e.what();
  }
}

TEST(DatasetMake, ResumeAfterAKillLosesNothing) {
  const fs::path full = temp_dir("resume_full"), cut = temp_dir("resume_cut");
  make_data(small_options(full));
  MakeDataOptions o = small_options(cut);
  o.after_shard = [](int k) {
    if (k == 1) throw Killed();
  };
  EXPECT_THROW(make_data(o), Killed);
  EXPECT_TRUE(fs::exists(cut / "shards/00001/index.json"));
  EXPECT_FALSE(fs::exists(cut / "shards/00002"));
  // A shard killed half-way: files but no index.json, and a writer's temporary file.
  fs::create_directories(cut / "shards/00002");
  std::ofstream(cut / "shards/00002/half.npz") << "partial";
  std::ofstream(cut / "objects/x.ply.tmp-123") << "partial";
  {
    const Dataset part = Dataset::open(cut.string());
    EXPECT_FALSE(part.complete());
    EXPECT_EQ(part.num_complete_shards(), 2);
  }
  EXPECT_THROW(make_data(small_options(cut)), Error);  // exists, no --resume
  MakeDataOptions other = small_options(cut);
  other.resume = true;
  other.grasps_per_object = 3;
  EXPECT_THROW(make_data(other), Error);  // other settings
  MakeDataOptions resume = small_options(cut);
  resume.resume = true;
  std::vector<int> redone;
  resume.after_shard = [&](int k) { redone.push_back(k); };
  const MakeDataSummary s = make_data(resume);
  EXPECT_EQ(redone, (std::vector<int>{2, 3}));
  EXPECT_EQ(s.shards_skipped, 2);
  expect_same_folders(full, cut);
}

TEST(DatasetMake, ShardedJobsMergeToTheSingleRunBytes) {
  const fs::path full = temp_dir("merge_full"), j0 = temp_dir("merge_j0"),
                 j1 = temp_dir("merge_j1"), merged = temp_dir("merge_out");
  make_data(small_options(full));
  MakeDataOptions o0 = small_options(j0), o1 = small_options(j1);
  o0.shard_count = o1.shard_count = 2;
  o1.shard_index = 1;
  make_data(o0);
  EXPECT_THROW(merge_datasets(merged.string(), {j0.string()}), Error);  // shards missing
  fs::remove_all(merged);
  make_data(o1);
  EXPECT_TRUE(fs::exists(j0 / "shards/00002/index.json"));
  EXPECT_FALSE(fs::exists(j0 / "shards/00001"));
  merge_datasets(merged.string(), {j0.string(), j1.string()});
  expect_same_folders(full, merged);
}

TEST(DatasetMake, SplitsAreDisjointByObjectAndTheLoaderReadsEverything) {
  const fs::path dir = temp_dir("loader");
  MakeDataOptions o = small_options(dir);
  o.num_objects = 10;
  o.objects_per_shard = 4;
  o.grasps_per_object = 1;
  make_data(o);
  const Dataset d = Dataset::open(dir.string());
  EXPECT_TRUE(d.complete());
  EXPECT_EQ(d.num_shards(), 3);
  EXPECT_EQ(d.objects().size(), 10u);
  std::map<std::string, std::set<std::string>> objects_of;
  std::map<std::string, int> n_split;
  for (const DatasetObject& ob : d.objects()) ++n_split[ob.split];
  EXPECT_EQ(n_split["test"], 1);
  EXPECT_EQ(n_split["val"], 1);
  EXPECT_EQ(n_split["train"], 8);
  int total = 0;
  for (const std::string& sp : dataset_splits()) {
    for (int i : d.sequences(sp)) {
      const DatasetEntry& e = d.entry(i);
      EXPECT_EQ(e.split, sp);
      EXPECT_EQ(d.object(e.object).split, sp);  // an object's clips live in its split only
      objects_of[sp].insert(e.object);
      ++total;
    }
  }
  EXPECT_EQ(total, d.size());
  for (const std::string& a : dataset_splits()) {
    for (const std::string& b : dataset_splits()) {
      if (a == b) continue;
      for (const std::string& ob : objects_of[a]) EXPECT_EQ(objects_of[b].count(ob), 0u);
    }
  }
  ASSERT_GT(d.size(), 0);
  // Every clip reads back, its mesh resolves to the dataset's object file, and left clips pair
  // with their right twins.
  int left = 0;
  for (int i = 0; i < d.size(); ++i) {
    const Sequence s = d.read(i);
    EXPECT_EQ(s.num_frames(), d.entry(i).frames);
    EXPECT_EQ(s.side, d.entry(i).side);
    const DatasetObject& ob = d.object(d.entry(i).object);
    const std::string mesh = s.side == "right" ? ob.mesh : ob.mesh_mirrored;
    EXPECT_EQ(fs::path(d.mesh_path(i)), (fs::path(d.dir()) / mesh).lexically_normal());
    EXPECT_TRUE(fs::exists(d.mesh_path(i)));
    left += s.side == "left";
  }
  EXPECT_EQ(2 * left, d.size());
  // Windows of 6 frames every 3 over 12-frame clips: starts 0, 3, 6.
  const std::vector<SequenceWindow> w = d.windows({0}, 6, 3);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[2].start, 6);
  EXPECT_TRUE(d.windows({0}, 30, 15).empty());  // shorter than one window
  const std::string text = describe_dataset(dir.string());
  EXPECT_NE(text.find("train"), std::string::npos);
  EXPECT_NE(text.find("3 of 3 complete"), std::string::npos);
  EXPECT_NE(text.find("grasp PD mm"), std::string::npos);
}

TEST(DatasetMake, StaticGraspFilesRoundTripAndFeedTheSamePath) {
  const fs::path dir = temp_dir("static");
  fs::create_directories(dir);
  const TriangleMesh box = test::resting_box(Vec3(0.07f, 0.05f, 0.04f));
  write_mesh((dir / "box.ply").string(), box.vertices, box.faces);
  StaticGraspFile f;
  f.obj_mesh = "box.ply";
  f.object = "mybox";
  f.grasps = grasps_from_above(test::closed_right_hand(), box, "mybox", 3, 0, nullptr);
  f.grasps[1].betas = Eigen::VectorXf::Constant(f.grasps[1].betas.size(), 0.5f);
  write_static_grasps((dir / "grasps.npz").string(), f);
  const StaticGraspFile r = read_static_grasps((dir / "grasps.npz").string());
  EXPECT_EQ(r.obj_mesh, "box.ply");
  EXPECT_EQ(r.object, "mybox");
  ASSERT_EQ(r.grasps.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(r.grasps[i].pose == f.grasps[i].pose);
    EXPECT_TRUE(r.grasps[i].betas == f.grasps[i].betas);
    EXPECT_TRUE(r.grasps[i].orient == f.grasps[i].orient);
    EXPECT_TRUE(r.grasps[i].transl == f.grasps[i].transl);
    EXPECT_EQ(r.grasps[i].type, f.grasps[i].type);
    EXPECT_EQ(r.grasps[i].contact_fingers, f.grasps[i].contact_fingers);
    EXPECT_FLOAT_EQ(r.grasps[i].penetration_depth, f.grasps[i].penetration_depth);
  }
  MakeDataOptions o;
  o.output = (dir / "ds").string();
  o.static_grasps = {(dir / "grasps.npz").string()};
  o.grasps_per_object = 0;
  o.hand = hand_file();
  o.progress = false;
  o.sequence.approach_frames = 8;
  o.sequence.carry_frames = 0;
  const MakeDataSummary s = make_data(o);
  EXPECT_EQ(s.grasps, 3);
  const Dataset d = Dataset::open(o.output);
  ASSERT_EQ(d.objects().size(), 1u);
  EXPECT_EQ(d.objects()[0].name, "mybox");
  ASSERT_GT(d.size(), 0);
  // The last frame of a right clip is its grasp (in the object's frame).
  const int i = d.sequences("train").front();
  const Sequence seq = d.read(i);
  const StaticGrasp& g = f.grasps[static_cast<size_t>(d.entry(i).grasp)];
  EXPECT_TRUE(Eigen::VectorXf(seq.hand_pose.row(seq.num_frames() - 1).transpose()) == g.pose);
}

TEST(DatasetMake, BadOptionsThrow) {
  MakeDataOptions o = small_options(temp_dir("bad"));
  o.objects_dir = "/nonexistent";
  EXPECT_THROW(make_data(o), Error);  // two object sources
  o = small_options(temp_dir("bad"));
  o.shard_index = 2;
  o.shard_count = 2;
  EXPECT_THROW(make_data(o), Error);
  EXPECT_THROW(Dataset::open(temp_dir("none").string()), Error);
}

TEST(DatasetMake, KindsSelectWhichProceduralObjectsAreMade) {
  MakeDataOptions o = small_options(temp_dir("kinds"));
  o.num_objects = 5;
  o.kinds = {"mug", "torus"};
  o.objects_per_shard = 5;
  make_data(o);
  const Dataset d = Dataset::open(o.output);
  ASSERT_EQ(d.objects().size(), 5u);
  std::map<std::string, int> per_kind;
  for (const DatasetObject& ob : d.objects()) {
    ++per_kind[ob.kind];
    EXPECT_EQ(ob.name.substr(0, ob.kind.size()), ob.kind);
  }
  EXPECT_EQ(per_kind, (std::map<std::string, int>{{"mug", 3}, {"torus", 2}}));
}

TEST(DatasetMake, UnknownKindIsNamedWithTheValidOnes) {
  MakeDataOptions o = small_options(temp_dir("bad_kind"));
  o.kinds = {"mug", "cup"};
  try {
    make_data(o);
    FAIL() << "expected gears::Error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--kinds"), std::string::npos) << m;
    EXPECT_NE(m.find("'cup'"), std::string::npos) << m;
    EXPECT_NE(m.find("box, sphere"), std::string::npos) << m;
    EXPECT_NE(m.find("pan"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(fs::path(o.output) / "dataset.json"));
  // Kinds select procedural objects only.
  o.kinds = {"mug"};
  o.num_objects = 0;
  o.objects_dir = GEARS_SOURCE_DIR;
  EXPECT_THROW(o.validate(), Error);
  // A negative SDF pitch would silently mean "automatic": an error naming the flag.
  o.kinds.clear();
  o.num_objects = 2;
  o.objects_dir.clear();
  o.validate();
  o.grasp.sdf_pitch = -0.001f;
  try {
    o.validate();
    ADD_FAILURE() << "a negative --sdf-pitch passed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--sdf-pitch"), std::string::npos) << e.what();
  }
}

// The real grasp synthesiser with varied hand shapes: every clip records the shape its grasp
// was optimised with (the posed hand with those betas touches the object at the grasp frame
// without going into it), the shapes differ between grasps, and the mirrored clip keeps it.
TEST(DatasetMake, HandShapesVaryAndAreTheGraspsOwn) {
  MakeDataOptions o = small_options(temp_dir("betas"));
  o.hand.clear();  // the open hand
  o.num_objects = 1;
  o.kinds = {"sphere"};
  o.object_resolution = 40;
  o.grasps_per_object = 2;
  o.grasp_source = nullptr;
  o.grasp.batch_size = 8;
  o.grasp.max_batches = 2;
  ASSERT_EQ(o.grasp.betas_std, 1.0f);  // make-data's default
  make_data(o);
  const Dataset d = Dataset::open(o.output);
  const HandModel right = HandModel::load((fs::path(o.output) / d.right_hand()).string());
  const TriangleMesh mesh = [&] {
    const MeshData md = read_mesh((fs::path(o.output) / d.objects()[0].mesh).string());
    return TriangleMesh(md.vertices, md.faces);
  }();
  const MeshQuery query(mesh);
  std::map<int, Eigen::VectorXf> right_betas, left_betas;
  for (int i = 0; i < d.size(); ++i) {
    const DatasetEntry& e = d.entry(i);
    const Sequence s = d.read(i);
    ASSERT_EQ(s.hand_betas.size(), right.num_betas());
    EXPECT_GT(s.hand_betas.norm(), 0.1f);
    (e.side == "right" ? right_betas : left_betas)[e.grasp] = s.hand_betas;
    if (e.side != "right") continue;
    // Back to the template frame: the object's pose at the grasp frame, inverted.
    const int t = e.grasp_frame;
    const HandPose hp =
        make_hand_pose(s.hand_betas, s.hand_orient.row(t).transpose(),
                       s.hand_pose.row(t).transpose(), s.hand_transl.row(t).transpose());
    RigidTransform obj;
    obj.R = axis_angle_to_matrix(Vec3d(s.obj_orient.row(t).transpose().cast<double>()));
    obj.t = s.obj_transl.row(t).transpose().cast<double>();
    const Points verts = obj.inverse().apply(pose_hand(right, hp).verts);
    EXPECT_LT(query.unsigned_distance_batch(verts).minCoeff(), 0.003f) << e.file;
    EXPECT_LT(penetration_depth(query, verts), 0.0025f) << e.file;
  }
  ASSERT_EQ(right_betas.size(), 2u);
  EXPECT_GT((right_betas[0] - right_betas[1]).norm(), 0.1f);
  EXPECT_EQ(left_betas, right_betas);
}

TEST(DatasetMake, SizeTransfersAddResizedTrainingCopiesAndLeaveTheRestAlone) {
  const fs::path plain = temp_dir("transfer_plain"), with = temp_dir("transfer_with");
  MakeDataOptions o = small_options(plain);
  o.num_objects = 3;  // one per split
  o.objects_per_shard = 2;
  o.grasp.stage1_steps = 5;  // the transfer's optimiser: a few steps are enough to test it
  o.grasp.stage2_steps = 10;
  // The cheap grasps hover over the top: let their transfers pass so that copies get clips.
  o.grasp.acceptance.max_penetration_depth = 1.0f;
  o.grasp.acceptance.max_intersection_volume = 1.0f;
  o.grasp.acceptance.min_contact_fingers = 0;
  o.grasp.acceptance.require_thumb = false;
  make_data(o);
  o.output = with.string();
  o.size_transfers = 2;
  o.transfer_min_scale = 0.7;
  o.transfer_max_scale = 1.3;
  const MakeDataSummary s = make_data(o);
  EXPECT_EQ(s.objects, 5);

  const Dataset d = Dataset::open(with.string());
  const nlohmann::json manifest = load_json((with / "dataset.json").string());
  std::map<std::string, std::string> shard_of;
  for (const auto& sh : manifest["shards"])
    for (const auto& n : sh["objects"]) shard_of[n.get<std::string>()] = sh["name"];
  int copies = 0;
  std::set<double> scales;
  for (const DatasetObject& ob : d.objects()) {
    if (ob.transfer_of.empty()) continue;
    ++copies;
    const DatasetObject& src = d.object(ob.transfer_of);
    EXPECT_EQ(src.split, "train");  // only training objects are copied
    EXPECT_EQ(ob.split, "train");
    EXPECT_EQ(ob.source, "transfer");
    EXPECT_EQ(shard_of[ob.name], shard_of[src.name]) << "a copy needs its source's grasps";
    EXPECT_GE(ob.scale, 0.7);
    EXPECT_LE(ob.scale, 1.3);
    scales.insert(ob.scale);
    // The copy's mesh is its source's, scaled about the bottom centre.
    const auto mesh_of = [&](const DatasetObject& x) {
      const MeshData md = read_mesh((with / x.mesh).string());
      return TriangleMesh(md.vertices, md.faces);
    };
    const TriangleMesh expected = scale_object(mesh_of(src), static_cast<float>(ob.scale));
    EXPECT_LT((mesh_of(ob).vertices - expected.vertices).cwiseAbs().maxCoeff(), 1e-5f);
  }
  EXPECT_EQ(copies, 2);
  EXPECT_EQ(scales.size(), 2u);
  // The transferred grasps were optimised: their tries are counted.
  EXPECT_GE(s.grasp_candidates, 2 * 3 * 2 + 2 * 2);
  // Everything the plain run made is byte-identical; the copies only add files.
  const auto a = folder_bytes(plain), b = folder_bytes(with);
  for (const auto& [k, v] : a) {
    if (k == "dataset.json" || k.find("index.json") != std::string::npos) continue;
    ASSERT_TRUE(b.count(k)) << k;
    EXPECT_TRUE(b.at(k) == v) << k << " differs";
  }
  // The copies' clips hold the resized object.
  int copy_clips = 0;
  for (int i = 0; i < d.size(); ++i) {
    const DatasetEntry& e = d.entry(i);
    if (d.object(e.object).transfer_of.empty()) continue;
    ++copy_clips;
    const Sequence seq = d.read(i);
    EXPECT_EQ(fs::path(seq.obj_mesh).stem().string(),
              e.side == "right" ? e.object : e.object + ".mirror")
        << e.file;
  }
  EXPECT_GT(copy_clips, 0);

  o = small_options(temp_dir("transfer_bad"));
  o.size_transfers = 1;
  o.transfer_min_scale = 1.2;
  o.transfer_max_scale = 1.1;
  EXPECT_THROW(make_data(o), Error);
}
