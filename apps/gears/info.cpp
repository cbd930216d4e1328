/// @file
/// @brief `gears info FILE`: a summary of any file gears reads.
#include <cmath>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/io/file_info.hpp"
#include "gears/io/mesh_io.hpp"

namespace gears::cli {

namespace {

/// The mesh as geometry code reads it: edges used by one face (open), by more than two
/// (non-manifold) or in the same direction by both (orientation flips); the enclosed volume
/// when it is closed. The inside test behind penetration depth and intersection volume votes
/// over ray parities (geometry/mesh_query.hpp), so small holes are fine and large ones are not.
void print_mesh_geometry_checks(const MeshData& mesh, std::ostream& out) {
  const TriangleMesh m(mesh.vertices, mesh.faces);
  const int open = m.open_edge_count(), non_manifold = m.non_manifold_edge_count(),
            flipped = m.inconsistent_edge_count();
  out << "  edges     " << open << " open, " << non_manifold << " non-manifold, " << flipped
      << " with flipped orientation\n";
  if (open > 0) {
    out << "  closed    no: inside tests (penetration, intersection volume) vote over rays, "
           "which small holes barely change; large openings make them wrong\n";
  } else if (flipped > 0) {
    out << "  closed    yes, but its faces do not agree on a side: no volume\n";
  } else {
    const double volume = m.volume();
    out << "  closed    yes, volume " << std::abs(volume) * 1e6 << " cm^3"
        << (volume < 0 ? " (the faces point inwards)" : "") << '\n';
  }
}

void run_info(const std::string& path, const std::string& unit) {
  std::error_code ec;
  GEARS_CHECK(std::filesystem::exists(path, ec), path, ": no such file or folder");
  if (std::filesystem::is_directory(path, ec)) {
    const std::filesystem::path dir(path);
    if (std::filesystem::exists(dir / "dataset.json", ec)) {
      std::cout << describe_json((dir / "dataset.json").string());
      return;
    }
    bool run = false;  // a training run (gears train -o RUN): its checkpoints
    for (const char* ckpt : {"best.ckpt", "last.ckpt"}) {
      if (!std::filesystem::exists(dir / ckpt, ec)) continue;
      std::cout << (run ? "\n" : "") << describe_checkpoint((dir / ckpt).string());
      run = true;
    }
    GEARS_CHECK(run, path,
                ": is a folder without dataset.json or checkpoints; give a file, a dataset "
                "folder or a training run's folder");
    return;
  }
  switch (file_kind(path)) {
    case FileKind::kNpz:
      std::cout << describe_npz(path);
      return;
    case FileKind::kNpy:
      std::cout << describe_npy(path);
      return;
    case FileKind::kJson:
      std::cout << describe_json(path);
      return;
    case FileKind::kCheckpoint:
      std::cout << describe_checkpoint(path);
      return;
    case FileKind::kMesh: {
      // What gears export wrote: its clip, not every frame's meshes merged into one.
      const std::string animation = describe_gears_glb(path);
      if (!animation.empty()) {
        std::cout << animation;
        return;
      }
      const MeshData mesh = [&] {
        const ScopedLogLevel summary_says_it(LogLevel::kError);  // its warnings are listed below
        return read_mesh(path, parse_length_unit(unit));
      }();
      std::cout << describe_mesh(path, mesh);
      print_mesh_geometry_checks(mesh, std::cout);
      return;
    }
    case FileKind::kUnknown:
      break;
  }
  GEARS_FAIL(path, ": unknown file type; gears info reads .npz, .npy, .json, .ckpt and ",
             "meshes (.obj, .ply, .stl, .off, .gltf, .glb)");
}

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "info",
      "Summarise a file gears reads (npz, npy, mesh, JSON, checkpoint, dataset, training run)");
  static std::string path;
  static std::string unit = "m";
  cmd->add_option("FILE", path,
                  "npz/npy file, mesh file, JSON file, checkpoint (.ckpt), dataset folder or "
                  "training run folder (its best.ckpt and last.ckpt)")
      ->required();
  cmd->add_option("--unit", unit, "Length unit of a mesh file: m, cm or mm")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->capture_default_str();
  cmd->callback([] { run_info(path, unit); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "info", add_info_command);

}  // namespace gears::cli
