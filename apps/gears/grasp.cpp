/// @file
/// @brief `gears grasp MESH|--kind K -o grasps.npz`: static grasps of one object (issue 4)
/// into a static grasp file (docs/DATA.md), for debugging the data engine, for demo scenes
/// and for users who want grasps of their own objects.
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/progress.hpp"
#include "gears/data/grasp_synthesis.hpp"
#include "gears/data/make_data.hpp"
#include "gears/data/object_mesh.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/io/mesh_io.hpp"

namespace gears::cli {

namespace {

void add_grasp_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "grasp", "Synthesise static grasps of one object (right hand, object frame) into an npz");
  static std::string mesh_path, output, hand_path, unit = "m", kind;
  static int count = 32, threads = 2, batch = 64, max_batches = 16;
  static uint64_t seed = 0, object_seed = 0;
  static double size = 0.1;
  static float betas_std = 0.0f;
  static float sdf_pitch = 0.0f;
  cmd->add_option("MESH", mesh_path, "object mesh (obj, ply, stl, off, glb; closed)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--kind", kind,
                  "instead of MESH, a procedural object of this kind (box, sphere, cylinder, "
                  "capsule, ellipsoid, torus, cone, superquadric, mug, bottle, hammer, pan), "
                  "written next to the output as <output>.obj");
  cmd->add_option("--size", size, "largest extent of the --kind object, m")->capture_default_str();
  cmd->add_option("--object-seed", object_seed, "proportions of the --kind object")
      ->capture_default_str();
  cmd->add_option("-o,--output", output,
                  "grasps.npz (the static grasp file of docs/DATA.md): betas (K,S), orient "
                  "(K,3), pose (K,45), transl (K,3), obj_mesh, object, side, penetration_depth "
                  "(K) m, intersection_volume (K) m³, contact_fingers (K) bits thumb..pinky, "
                  "stability (K), type (K) power/precision")
      ->required()
      ->check(output_file({".npz"}));
  cmd->add_option("--count", count,
                  "grasps wanted (default 32); 0 with --kind writes the object's mesh alone "
                  "(<output>.obj, no npz), e.g. to pair it with a grasp file made elsewhere")
      ->check(non_negative());
  cmd->add_option("--seed", seed, "random seed (same seed, same grasps)");
  cmd->add_option("--hand", hand_path, "hand file (default: the shipped open right hand)");
  cmd->add_option("--betas-std", betas_std,
                  "σ of each hand-shape coefficient, drawn per grasp (default 0: the mean hand)")
      ->check(non_negative());
  cmd->add_option("--unit", unit,
                  "unit of the mesh file: m, cm or mm (default m); the grasp file records it for "
                  "make-data --static-grasps")
      ->check(CLI::IsMember({"m", "cm", "mm"}));
  cmd->add_option("--batch", batch, "candidates optimised at once (default 64)")->check(positive());
  cmd->add_option("--max-batches", max_batches, "give up after this many batches (default 16)")
      ->check(positive());
  cmd->add_option("--threads", threads, "LibTorch threads (default 2)")->check(positive());
  cmd->add_option("--sdf-pitch", sdf_pitch,
                  "spacing of the signed-distance grid the optimisation reads, m (default 0: "
                  "2.5 mm, finer than a mug's wall)");
  cmd->callback([] {
    namespace fs = std::filesystem;
    GEARS_CHECK(mesh_path.empty() != kind.empty(),
                "grasp: give either a MESH file or --kind NAME (a procedural object)");
    GEARS_CHECK(betas_std >= 0, "grasp: --betas-std must be ≥ 0, got ", betas_std);
    GEARS_CHECK(sdf_pitch >= 0, "grasp: --sdf-pitch must be ≥ 0 m (0: automatic), got ", sdf_pitch);
    GEARS_CHECK(count > 0 || !kind.empty(),
                "grasp: --count 0 writes a --kind object's mesh alone; with a MESH file there is "
                "nothing to do (ask for one grasp or more)");
    torch::set_num_threads(threads);
    std::string name, obj_mesh;
    TriangleMesh object;
    const fs::path out_dir = fs::absolute(output).parent_path();
    if (!kind.empty()) {
      ProceduralObject po = make_procedural_object(parse_object_kind(kind), size, object_seed);
      name = po.name;
      object = std::move(po.mesh);
      fs::path mesh_file = output;
      mesh_file.replace_extension(".obj");
      if (!out_dir.empty()) fs::create_directories(out_dir);
      write_mesh(mesh_file.string(), object.vertices, object.faces);
      obj_mesh = mesh_file.filename().string();
      if (count == 0) {
        log_info("grasp: wrote the mesh of '" + name + "' to " + mesh_file.string() +
                 " (--count 0: no grasps, no npz)");
        return;
      }
    } else {
      const MeshData mesh = read_mesh(mesh_path, parse_length_unit(unit));
      object = TriangleMesh(mesh.vertices, mesh.faces);
      if (!object.is_watertight())
        log_warn("grasp: '" + mesh_path + "' is not closed; inside tests fall back to ray votes");
      // YCB-style folders name the object, not the file (".../025_mug/textured.obj").
      const fs::path mp(mesh_path);
      name = object_name_of_mesh(mesh_path);
      obj_mesh = fs::relative(fs::absolute(mp), out_dir).generic_string();
    }
    const HandModel hand = load_hand(hand_path, "right");
    GraspSynthesisOptions o;
    o.count = count;
    o.batch_size = batch;
    o.max_batches = max_batches;
    o.betas_std = betas_std;
    o.sdf_pitch = sdf_pitch;
    ProgressBar bar(count, "grasp " + name, "grasps");
    int shown = 0;
    GraspSynthesisStats st;
    StaticGraspFile file;
    file.grasps = synthesize_grasps(
        hand, object, name, o, seed,
        [&](int accepted, int tried) {
          bar.tick(accepted - shown);
          shown = accepted;
          bar.set_postfix("tried " + std::to_string(tried));
        },
        &st);
    bar.finish();
    const int K = static_cast<int>(file.grasps.size());
    GEARS_CHECK(K > 0, "grasp: no grasp of '", name, "' met the acceptance rule in ", st.tried,
                " candidates (", st.rejected_penetration, " too deep, ", st.rejected_contacts,
                " too few contacts, ", st.rejected_volume, " too much volume, ",
                st.rejected_support,
                " below the support plane); raise --max-batches or check that the mesh is "
                "closed and in metres");
    file.obj_mesh = obj_mesh;
    // Always recorded, so that make-data reads the mesh in it whatever its own --unit is (a
    // --kind object's mesh is written in metres).
    file.obj_mesh_unit = mesh_path.empty() ? "m" : unit;
    file.object = name;
    write_static_grasps(output, file);
    log_info("grasp: " + std::to_string(K) + " grasps of '" + name + "' (" +
             std::to_string(st.tried) + " candidates, " + std::to_string(st.accepted) +
             " accepted, " + std::to_string(st.duplicates) +
             " duplicates; rejected: " + std::to_string(st.rejected_penetration) + " too deep, " +
             std::to_string(st.rejected_contacts) + " too few contacts, " +
             std::to_string(st.rejected_volume) + " too much volume, " +
             std::to_string(st.rejected_support) + " below the support plane) -> " + output);
    if (K < count)
      log_warn("grasp: found " + std::to_string(K) + " of " + std::to_string(count) +
               " grasps; raise --max-batches or check that the mesh is closed and in metres");
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "grasp", add_grasp_command);

}  // namespace gears::cli
