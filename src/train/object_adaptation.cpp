#include "gears/train/object_adaptation.hpp"

#include <chrono>
#include <filesystem>
#include <set>
#include <sstream>

#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/data/dataset.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/torch_ik.hpp"
#include "gears/nn/checkpoint.hpp"
#include "gears/train/trainer.hpp"

namespace fs = std::filesystem;

namespace gears {

MakeDataOptions ObjectAdaptationOptions::default_data() {
  MakeDataOptions d;
  d.sequences_per_grasp = 1;
  d.left_hands = false;  // a left clip is its right clip mirrored, and training mirrors it back
  d.seed = 2;
  return d;
}

void ObjectAdaptationOptions::validate() const {
  GEARS_CHECK(fs::is_regular_file(mesh), "adapt: mesh ", mesh, " does not exist");
  GEARS_CHECK(fs::is_regular_file(model), "adapt: model ", model, " does not exist");
  GEARS_CHECK(!output.empty(), "adapt: give the adapted checkpoint's file (-o OUT.ckpt)");
  GEARS_CHECK(grasps > 0, "adapt: --grasps must be positive, got ", grasps);
  GEARS_CHECK(epochs > 0, "adapt: --epochs must be positive, got ", epochs);
  GEARS_CHECK(lr > 0 && lr_min > 0 && lr_min <= lr, "adapt: the learning rates must satisfy ",
              "0 < lr_min ≤ lr, got lr ", lr, ", lr_min ", lr_min);
}

namespace {

/// The object's copy in its own folder: make-data makes clips of every mesh in a folder.
std::string copy_object(const std::string& mesh, const fs::path& folder) {
  fs::create_directories(folder);
  const fs::path copy = folder / fs::path(mesh).filename();
  if (!fs::exists(copy)) {
    const fs::path part = copy.string() + ".part";
    fs::copy_file(mesh, part, fs::copy_options::overwrite_existing);
    fs::rename(part, copy);
  }
  return folder.string();
}

/// The clips of the object, made or finished (a killed make-data resumes).
Dataset make_clips(const ObjectAdaptationOptions& o, const fs::path& work) {
  MakeDataOptions d = o.data;
  d.objects_dir = copy_object(o.mesh, work / "object");
  d.output = (work / "data").string();
  d.grasps_per_object = o.grasps;
  d.progress = o.progress;
  // A resume checks that the settings are the stored ones, and skips the complete shards.
  d.resume = fs::exists(work / "data" / "dataset.json");
  make_data(d);
  return Dataset::open(d.output);
}

/// What adapt records of the mesh it adapted to, so that a later use on another mesh is told:
/// its vertex and face counts and bounding box (m).
nlohmann::json mesh_fingerprint(const TriangleMesh& mesh) {
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose().cast<double>();
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose().cast<double>();
  return {{"vertices", mesh.vertices.rows()},
          {"faces", mesh.faces.rows()},
          {"box_min_m", {lo.x(), lo.y(), lo.z()}},
          {"box_max_m", {hi.x(), hi.y(), hi.z()}}};
}

/// The largest distance between corresponding corners of two recorded boxes (m).
double box_difference(const nlohmann::json& a, const nlohmann::json& b) {
  double d = 0;
  for (const char* corner : {"box_min_m", "box_max_m"})
    for (int k = 0; k < 3; ++k)
      d = std::max(d,
                   std::abs(a.at(corner).at(k).get<double>() - b.at(corner).at(k).get<double>()));
  return d;
}

}  // namespace

std::string adapted_to_other_mesh(const Checkpoint& checkpoint, const TriangleMesh& mesh) {
  const nlohmann::json& meta = checkpoint.meta;
  if (!meta.is_object() || !meta.contains("adapted_to")) return "";
  const nlohmann::json& to = meta["adapted_to"];
  if (!to.contains("mesh_fingerprint")) return "";
  const nlohmann::json& was = to["mesh_fingerprint"];
  const nlohmann::json now = mesh_fingerprint(mesh);
  std::ostringstream why;
  if (was.at("vertices") != now.at("vertices") || was.at("faces") != now.at("faces"))
    why << "it had " << was.at("vertices") << " vertices and " << was.at("faces")
        << " faces, this one " << now.at("vertices") << " and " << now.at("faces");
  else if (const double d = box_difference(was, now); d > 1e-3)
    why << "their bounding boxes differ by up to " << d * 1e3 << " mm";
  else
    return "";
  return "the model was adapted to object '" + to.value("object", std::string("?")) + "' (" +
         to.value("mesh", std::string("?")) + ") and this mesh is another: " + why.str() +
         "; adapt it to this mesh with `gears adapt`, or use the model it was adapted from (" +
         to.value("base_model", std::string("?")) + ")";
}

ObjectAdaptationResult adapt_to_object(const ObjectAdaptationOptions& o) {
  o.validate();
  const auto start = std::chrono::steady_clock::now();
  const fs::path work = o.work_dir.empty() ? fs::path(o.output + ".work") : fs::path(o.work_dir);
  const Dataset clips = make_clips(o, work);
  ObjectAdaptationResult result;
  // One object: make-data puts it in the training split (splits start from three objects).
  const std::vector<int> ids = clips.sequences("train");
  GEARS_CHECK(!ids.empty(), "adapt: no grasp of ", o.mesh, " was accepted (", work / "data",
              "); is the mesh closed and in the unit given (--unit)?");
  result.object = clips.entry(ids.front()).object;
  result.clips = static_cast<int>(ids.size());
  std::set<int> grasps;
  for (int id : ids) grasps.insert(clips.entry(id).grasp);
  result.grasps = static_cast<int>(grasps.size());

  // The base model's networks and losses, with a fine-tuning schedule of its own.
  ModelConfig config = load_checkpoint(o.model).config;
  config.train.lr = o.lr;
  config.train.lr_min = o.lr_min;
  config.train.epochs = o.epochs;
  config.train.t0_epochs = o.epochs;
  const HandModel hand = dataset_right_hand(clips);
  TrainOptions t;
  t.run_dir = (work / "run").string();
  t.resume = fs::exists(work / "run" / "state.pt");
  t.threads = o.threads;
  t.init_from = o.model;
  t.freeze_init = true;
  t.dataset_summary = (work / "data").string();
  Trainer trainer(config, load_training_set(t.dataset_summary, "train", config, &hand),
                  TrainingSet{}, rest_skeleton_tensor(hand), t);
  const std::vector<EpochRecord> log = trainer.run();
  GEARS_CHECK(!log.empty(), "adapt: the training run ", t.run_dir, " recorded no epoch");
  result.first_epoch_mpjpe = log.front().train_mpjpe;
  result.last_epoch_mpjpe = log.back().train_mpjpe;
  result.init_mpjpe = log.back().train_init_mpjpe;

  Checkpoint last = load_checkpoint(t.run_dir + "/last.ckpt");
  last.meta["adapted_to"] = {
      {"object", result.object},
      {"mesh", fs::absolute(o.mesh).lexically_normal().string()},
      {"grasps", result.grasps},
      {"clips", result.clips},
      {"base_model", o.model},
      {"mesh_fingerprint", mesh_fingerprint(TriangleMesh::load(o.mesh, o.data.unit))}};
  save_checkpoint(o.output, last.model, last.config, last.meta);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace gears
