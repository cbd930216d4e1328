/// @file
/// @brief `gears grasp MESH -o grasps.npz`: static grasps of one object (issue 4), for
/// debugging the data engine and for users who want grasps of their own objects.
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/progress.hpp"
#include "gears/data/grasp_synthesis.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/npz.hpp"

namespace gears::cli {

namespace {

void add_grasp_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "grasp", "Synthesise static grasps of one object (right hand, object frame) into an npz");
  static std::string mesh_path, output, hand_path, unit = "m";
  static int count = 32, threads = 2, batch = 64, max_batches = 16;
  static uint64_t seed = 0;
  cmd->add_option("MESH", mesh_path, "object mesh (obj, ply, stl, off, glb; closed)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", output,
                  "grasps.npz: betas (K,S), orient (K,3), pose (K,45), transl (K,3), "
                  "penetration_depth (K) m, intersection_volume (K) m³, contact_fingers (K) "
                  "bits thumb..pinky, stability (K), precision (K) 1 = precision grasp")
      ->required();
  cmd->add_option("--count", count, "grasps wanted (default 32)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", seed, "random seed (same seed, same grasps)");
  cmd->add_option("--hand", hand_path, "hand file (default: the shipped open right hand)");
  cmd->add_option("--unit", unit, "unit of the mesh file: m, cm or mm (default m)");
  cmd->add_option("--batch", batch, "candidates optimised at once (default 64)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-batches", max_batches, "give up after this many batches (default 16)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", threads, "LibTorch threads (default 2)")->check(CLI::PositiveNumber);
  cmd->callback([] {
    GEARS_CHECK(std::filesystem::path(output).extension() == ".npz", "grasp: output '", output,
                "' must end in .npz");
    torch::set_num_threads(threads);
    const MeshData mesh = read_mesh(mesh_path, parse_length_unit(unit));
    const TriangleMesh object(mesh.vertices, mesh.faces);
    if (!object.is_watertight())
      log_warn("grasp: '" + mesh_path + "' is not closed; inside tests fall back to ray votes");
    const HandModel hand = load_hand(hand_path, "right");
    GraspSynthesisOptions o;
    o.count = count;
    o.batch_size = batch;
    o.max_batches = max_batches;
    // YCB-style folders name the object, not the file (".../025_mug/textured.obj").
    const std::filesystem::path mp(mesh_path);
    std::string name = mp.stem().string();
    if ((name == "textured" || name == "model" || name == "mesh") && mp.has_parent_path())
      name = std::filesystem::absolute(mp).parent_path().filename().string();
    ProgressBar bar(count, "grasp " + name, "grasps");
    int shown = 0;
    GraspSynthesisStats st;
    const std::vector<StaticGrasp> grasps = synthesize_grasps(
        hand, object, name, o, seed,
        [&](int accepted, int tried) {
          bar.tick(accepted - shown);
          shown = accepted;
          bar.set_postfix("tried " + std::to_string(tried));
        },
        &st);
    bar.finish();

    const int K = static_cast<int>(grasps.size());
    const int S = hand.num_betas();
    MatrixXfR betas = MatrixXfR::Zero(K, S), orient(K, 3), pose(K, 45), transl(K, 3);
    Eigen::VectorXf pd(K), iv(K), stab(K);
    Eigen::VectorXi fingers(K), precision(K);
    for (int k = 0; k < K; ++k) {
      const StaticGrasp& g = grasps[k];
      betas.row(k).head(g.betas.size()) = g.betas.transpose();
      orient.row(k) = g.orient.transpose();
      pose.row(k) = g.pose.transpose();
      transl.row(k) = g.transl.transpose();
      pd[k] = g.penetration_depth;
      iv[k] = g.intersection_volume;
      stab[k] = g.stability;
      fingers[k] = g.contact_fingers;
      precision[k] = g.type == "precision";
    }
    Npz npz;
    npz.set("betas", betas, {K, S});
    npz.set("orient", orient, {K, 3});
    npz.set("pose", pose, {K, 45});
    npz.set("transl", transl, {K, 3});
    npz.set("penetration_depth", pd);
    npz.set("intersection_volume", iv);
    npz.set_int("contact_fingers", fingers);
    npz.set("stability", stab);
    npz.set_int("precision", precision);
    npz.set_string("object", name);
    npz.set_string("side", "right");
    npz.save(output);
    log_info("grasp: " + std::to_string(K) + " grasps of '" + name + "' (" +
             std::to_string(st.tried) + " candidates, " + std::to_string(st.accepted) +
             " accepted, " + std::to_string(st.duplicates) + " duplicates) -> " + output);
    if (K < count)
      log_warn("grasp: found " + std::to_string(K) + " of " + std::to_string(count) +
               " grasps; raise --max-batches or check that the mesh is closed and in metres");
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "grasp", add_grasp_command);

}  // namespace gears::cli
