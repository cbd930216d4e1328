/// @file
/// @brief `gears info FILE`: a summary of any file gears reads.
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "gears/core/error.hpp"
#include "gears/io/file_info.hpp"
#include "gears/io/mesh_io.hpp"

namespace gears::cli {

namespace {

/// Extension point for mesh checks beyond what io knows (geometry: watertightness,
/// manifoldness, volume). Prints extra "  name  value" lines for `mesh`.
void print_mesh_geometry_checks(const MeshData& mesh, std::ostream& out) {
  (void)mesh;
  (void)out;
}

void run_info(const std::string& path, const std::string& unit) {
  std::error_code ec;
  GEARS_CHECK(std::filesystem::exists(path, ec), path, ": no such file or folder");
  if (std::filesystem::is_directory(path, ec)) {
    const std::string manifest = (std::filesystem::path(path) / "dataset.json").string();
    GEARS_CHECK(std::filesystem::exists(manifest, ec), path,
                ": is a folder without dataset.json; give a file or a dataset folder");
    std::cout << describe_json(manifest);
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
    case FileKind::kMesh: {
      const MeshData mesh = read_mesh(path, parse_length_unit(unit));
      std::cout << describe_mesh(path, mesh);
      print_mesh_geometry_checks(mesh, std::cout);
      return;
    }
    case FileKind::kUnknown:
      break;
  }
  GEARS_FAIL(path, ": unknown file type; gears info reads .npz, .npy, .json and meshes ",
             "(.obj, .ply, .stl, .off, .gltf, .glb)");
}

void add_info_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("info", "Summarise a file gears reads (npz, npy, mesh, JSON, dataset)");
  static std::string path;
  static std::string unit = "m";
  cmd->add_option("FILE", path, "npz/npy file, mesh file, JSON file or dataset folder")->required();
  cmd->add_option("--unit", unit, "Length unit of a mesh file: m, cm or mm")
      ->check(CLI::IsMember({"m", "cm", "mm"}))
      ->capture_default_str();
  cmd->callback([] { run_info(path, unit); });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "info", add_info_command);

}  // namespace gears::cli
