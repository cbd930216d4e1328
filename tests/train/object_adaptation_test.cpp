/// @file
/// @brief adapt_to_object on a tiny model and cheap grasps of a box: the adapted checkpoint keeps
/// the base JointInitNet and changes the displacement stage, which learns the box's clips; its
/// meta says what it was adapted to, and a use on another mesh is told; a second call resumes
/// (nothing is redone); bad input is named.
#include <gtest/gtest.h>

#include <filesystem>

#include "data/sequence_test_util.hpp"
#include "gears/core/error.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/train/object_adaptation.hpp"
#include "train/train_test_util.hpp"

namespace fs = std::filesystem;
using namespace gears;

namespace {

/// The adaptation of a 6 cm box by a tiny untrained model, in a fresh folder.
ObjectAdaptationOptions tiny_adaptation(const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const TriangleMesh box = test::resting_box(Vec3(0.06f, 0.06f, 0.06f));
  write_mesh((dir / "box.obj").string(), box.vertices, box.faces);
  test::closed_right_hand().save((dir / "hand.npz").string());
  ModelConfig c = test::tiny_train_config();
  torch::manual_seed(3);
  GearsModel model(c);
  save_checkpoint((dir / "base.ckpt").string(), model, c);

  ObjectAdaptationOptions o;
  o.mesh = (dir / "box.obj").string();
  o.model = (dir / "base.ckpt").string();
  o.output = (dir / "box.ckpt").string();
  o.grasps = 4;
  o.epochs = 5;
  o.lr = o.lr_min = 5e-3;
  o.threads = 1;
  o.progress = false;
  o.data.hand = (dir / "hand.npz").string();
  o.data.object_resolution = 20;
  o.data.sequence.approach_frames = 8;
  o.data.sequence.carry_frames = 4;
  o.data.grasp_source = test::grasps_touching_the_top;
  o.data.sequences_per_grasp = 2;
  o.data.left_hands = true;
  return o;
}

}  // namespace

TEST(ObjectAdaptation, FineTunesTheDisplacementStageOnTheObjectsOwnClips) {
  const fs::path dir = test::temp_run("adapt");
  const ObjectAdaptationOptions o = tiny_adaptation(dir);
  const ObjectAdaptationResult r = adapt_to_object(o);
  EXPECT_EQ(r.object, "box");
  EXPECT_EQ(r.grasps, 4);
  EXPECT_EQ(r.clips, 4 * 2 * 2);  // two reaches per grasp, each also as a left hand (set below)
  EXPECT_LT(r.last_epoch_mpjpe, r.first_epoch_mpjpe);
  EXPECT_GT(r.init_mpjpe, 0);

  const Checkpoint base = load_checkpoint(o.model), adapted = load_checkpoint(o.output);
  const auto theirs = base.model->named_parameters();
  int changed = 0;
  for (const auto& p : adapted.model->named_parameters()) {
    const bool same = torch::equal(p.value(), theirs[p.key()]);
    if (p.key().rfind("joint_init.", 0) == 0)
      EXPECT_TRUE(same) << p.key() << ": the JointInitNet must stay frozen";
    else
      changed += !same;
  }
  EXPECT_GT(changed, 0) << "the displacement stage did not change";
  const nlohmann::json& meta = adapted.meta["adapted_to"];
  EXPECT_EQ(meta["object"], "box");
  EXPECT_EQ(meta["grasps"], 4);
  EXPECT_EQ(meta["base_model"], o.model);
  EXPECT_EQ(adapted.meta["freeze_init"], true);
  // No validation clips: the meta has the training error and no validation error.
  EXPECT_NEAR(adapted.meta["train_mpjpe_mm"].get<double>(), 1e3 * r.last_epoch_mpjpe, 1e-6);
  EXPECT_FALSE(adapted.meta.contains("val_mpjpe_mm"));

  // The mesh it was adapted to, and another: only the other one is reported, and named.
  const TriangleMesh same = TriangleMesh::load(o.mesh);
  EXPECT_EQ(adapted_to_other_mesh(adapted, same), "");
  EXPECT_EQ(adapted_to_other_mesh(base, same), "") << "the base model is adapted to nothing";
  const TriangleMesh wider = test::resting_box(Vec3(0.08f, 0.06f, 0.06f));
  const std::string other = adapted_to_other_mesh(adapted, wider);
  EXPECT_NE(other.find("adapted to object 'box'"), std::string::npos) << other;
  EXPECT_NE(other.find("bounding boxes differ by up to 10 mm"), std::string::npos) << other;

  // Run again: the clips and the run are complete, nothing trains again.
  const auto log_time = fs::last_write_time(dir / "box.ckpt.work" / "run" / "log.csv");
  const ObjectAdaptationResult again = adapt_to_object(o);
  EXPECT_EQ(fs::last_write_time(dir / "box.ckpt.work" / "run" / "log.csv"), log_time);
  EXPECT_NEAR(again.last_epoch_mpjpe, r.last_epoch_mpjpe, 1e-6);  // from log.csv
  for (const auto& p : load_checkpoint(o.output).model->named_parameters())
    EXPECT_TRUE(torch::equal(p.value(), adapted.model->named_parameters()[p.key()])) << p.key();
  fs::remove_all(dir);
}

TEST(ObjectAdaptation, BadInputIsNamed) {
  const fs::path dir = test::temp_run("adapt_bad");
  ObjectAdaptationOptions o = tiny_adaptation(dir);
  auto message = [](const ObjectAdaptationOptions& opt) {
    try {
      adapt_to_object(opt);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ObjectAdaptationOptions missing = o;
  missing.mesh = (dir / "nothing.obj").string();
  EXPECT_NE(message(missing).find("nothing.obj"), std::string::npos) << message(missing);
  ObjectAdaptationOptions no_grasps = o;
  no_grasps.grasps = 0;
  EXPECT_NE(message(no_grasps).find("--grasps"), std::string::npos) << message(no_grasps);
  ObjectAdaptationOptions none_accepted = o;
  none_accepted.data.grasp_source = [](const HandModel&, const TriangleMesh&, const std::string&,
                                       int, uint64_t,
                                       GraspSynthesisStats*) { return std::vector<StaticGrasp>{}; };
  EXPECT_NE(message(none_accepted).find("no grasp of"), std::string::npos)
      << message(none_accepted);
  fs::remove_all(dir);
}
