/// @file
/// @brief Mesh import through assimp, with validation and repair; OBJ/PLY export.
#include "gears/io/mesh_io.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "gears/core/error.hpp"
#include "gears/core/log.hpp"
#include "gears/core/paths.hpp"
#include "gears/io/atomic_file.hpp"

namespace fs = std::filesystem;

namespace gears {

namespace {

// Exact-position key for welding; -0 and +0 are folded together by the caller.
struct PosKey {
  uint32_t x, y, z;
  bool operator==(const PosKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PosHash {
  size_t operator()(const PosKey& k) const {
    return (static_cast<size_t>(k.x) * 73856093u) ^ (static_cast<size_t>(k.y) * 19349663u) ^
           (static_cast<size_t>(k.z) * 83492791u);
  }
};

uint32_t bits(float f) {
  f += 0.0f;  // -0 → +0
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

void warn(MeshData* m, const std::string& msg) {
  m->warnings.push_back(msg);
  log_warn(msg);
}

const char* unit_name(LengthUnit u) {
  switch (u) {
    case LengthUnit::kMetre:
      return "m";
    case LengthUnit::kCentimetre:
      return "cm";
    case LengthUnit::kMillimetre:
      return "mm";
  }
  return "?";
}

// Removes degenerate faces and unreferenced vertices, warning about each kind.
void clean(const std::string& path, MeshData* m) {
  const Points& V = m->vertices;
  std::vector<int> keep;
  keep.reserve(static_cast<size_t>(m->faces.rows()));
  int repeated = 0, zero_area = 0;
  for (int f = 0; f < m->faces.rows(); ++f) {
    const int a = m->faces(f, 0), b = m->faces(f, 1), c = m->faces(f, 2);
    if (a == b || b == c || a == c) {
      ++repeated;
      continue;
    }
    const Vec3d pa = V.row(a).cast<double>(), pb = V.row(b).cast<double>(),
                pc = V.row(c).cast<double>();
    const double twice_area = (pb - pa).cross(pc - pa).norm();
    const double longest2 =
        std::max({(pb - pa).squaredNorm(), (pc - pb).squaredNorm(), (pa - pc).squaredNorm()});
    // Collinear float vertices leave a rounding residue of ~1e-7 relative; anything this thin
    // has no usable normal.
    if (!(twice_area > 1e-9 * longest2)) {
      ++zero_area;
      continue;
    }
    keep.push_back(f);
  }
  if (repeated + zero_area > 0) {
    warn(m, path + ": removed " + std::to_string(repeated + zero_area) + " degenerate faces (" +
                std::to_string(repeated) + " with a repeated vertex, " + std::to_string(zero_area) +
                " of zero area)");
    Faces kept(static_cast<Eigen::Index>(keep.size()), 3);
    for (size_t i = 0; i < keep.size(); ++i)
      kept.row(static_cast<Eigen::Index>(i)) = m->faces.row(keep[i]);
    m->faces = std::move(kept);
  }
  GEARS_CHECK(m->faces.rows() > 0, path, ": the mesh has no triangles",
              repeated + zero_area > 0 ? " (all faces are degenerate)" : "",
              "; check that the file holds a surface mesh");

  std::vector<int> remap(static_cast<size_t>(V.rows()), -1);
  int used = 0;
  for (int f = 0; f < m->faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      int& r = remap[static_cast<size_t>(m->faces(f, k))];
      if (r < 0) r = used++;
    }
  }
  if (used < V.rows()) {
    warn(m, path + ": removed " + std::to_string(V.rows() - used) + " unreferenced vertices");
    Points compact(used, 3);
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      if (remap[static_cast<size_t>(v)] >= 0) compact.row(remap[static_cast<size_t>(v)]) = V.row(v);
    }
    for (int f = 0; f < m->faces.rows(); ++f) {
      for (int k = 0; k < 3; ++k) m->faces(f, k) = remap[static_cast<size_t>(m->faces(f, k))];
    }
    m->vertices = std::move(compact);
  }
}

void check_mesh_arrays(const std::string& path, const Points& vertices, const Faces& faces) {
  for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
    GEARS_CHECK(vertices.row(v).allFinite(), path, ": vertex ", v,
                " has a NaN or Inf coordinate; fix the mesh");
  }
  const Eigen::Index n = vertices.rows();
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      GEARS_CHECK(faces(f, k) >= 0 && faces(f, k) < n, path, ": face ", f, " uses vertex ",
                  faces(f, k), ", outside [0, ", n, "); the mesh is damaged");
    }
  }
}

void write_obj(std::ostream& out, const Points& V, const Faces& F) {
  char line[128];
  out << "# written by gears\n";
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    std::snprintf(line, sizeof(line), "v %.9g %.9g %.9g\n", V(v, 0), V(v, 1), V(v, 2));
    out << line;
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    out << "f " << F(f, 0) + 1 << ' ' << F(f, 1) + 1 << ' ' << F(f, 2) + 1 << '\n';
  }
}

void write_ply(std::ostream& out, const Points& V, const Faces& F) {
  out << "ply\nformat binary_little_endian 1.0\ncomment written by gears\n"
      << "element vertex " << V.rows() << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << F.rows() << "\nproperty list uchar int vertex_indices\nend_header\n";
  // Points is row-major: the vertex block is exactly x y z per vertex, as PLY wants.
  out.write(reinterpret_cast<const char*>(V.data()),
            static_cast<std::streamsize>(sizeof(float) * V.size()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const char three = 3;
    out.write(&three, 1);
    out.write(reinterpret_cast<const char*>(F.row(f).data()), 3 * sizeof(int32_t));
  }
}

}  // namespace

LengthUnit parse_length_unit(const std::string& s) {
  if (s == "m") return LengthUnit::kMetre;
  if (s == "cm") return LengthUnit::kCentimetre;
  if (s == "mm") return LengthUnit::kMillimetre;
  GEARS_FAIL("unknown length unit '", s, "'; use m, cm or mm");
}

double metres_per_unit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre:
      return 1.0;
    case LengthUnit::kCentimetre:
      return 0.01;
    case LengthUnit::kMillimetre:
      return 0.001;
  }
  return 1.0;
}

MeshData read_mesh(const std::string& path, LengthUnit unit) {
  std::error_code ec;
  GEARS_CHECK(fs::exists(path, ec), path, ": no such file; check the path");
  GEARS_CHECK(fs::is_regular_file(path, ec), path, ": is not a file");
  {
    std::ifstream probe(path, std::ios::binary);
    GEARS_CHECK(probe.is_open(), path, ": cannot read (", std::strerror(errno), ")");
  }

  Assimp::Importer importer;
  // Geometry only: dropping normals, UVs and colours lets JoinIdenticalVertices weld across
  // texture seams, which the inside tests and signed distances need.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS |
                                  aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_RemoveComponent | aiProcess_Triangulate |
                         aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                         aiProcess_SortByPType;
  const aiScene* scene = importer.ReadFile(path, flags);
  GEARS_CHECK(scene != nullptr, path, ": cannot read as a mesh (", importer.GetErrorString(),
              "); gears reads OBJ, PLY, STL, OFF and glTF/GLB");
  GEARS_CHECK(scene->mNumMeshes > 0, path,
              ": the file holds no triangle mesh; check that it is a surface mesh, not points or "
              "lines");

  MeshData m;
  std::vector<float> xyz;
  std::vector<int32_t> idx;
  std::unordered_map<PosKey, int, PosHash> weld;
  const float scale = static_cast<float>(metres_per_unit(unit));
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    std::vector<int> local(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      GEARS_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), path, ": vertex ",
                  v, " of mesh ", mi, " has a NaN or Inf coordinate; fix the mesh");
      const PosKey key{bits(p.x), bits(p.y), bits(p.z)};
      auto [it, inserted] = weld.emplace(key, static_cast<int>(xyz.size() / 3));
      if (inserted) {
        xyz.push_back(p.x * scale);
        xyz.push_back(p.y * scale);
        xyz.push_back(p.z * scale);
      }
      local[v] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points/lines left after SortByPType
      for (int k = 0; k < 3; ++k) {
        const unsigned i = face.mIndices[k];
        GEARS_CHECK(i < mesh->mNumVertices, path, ": face ", f, " of mesh ", mi, " uses vertex ", i,
                    ", outside [0, ", mesh->mNumVertices, "); the mesh is damaged");
        idx.push_back(local[i]);
      }
    }
  }
  m.vertices = Eigen::Map<const Points>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
  m.faces = Eigen::Map<const Faces>(idx.data(), static_cast<Eigen::Index>(idx.size() / 3), 3);
  GEARS_CHECK(m.vertices.rows() > 0 && m.faces.rows() > 0, path,
              ": the mesh is empty (no triangles); check that the file holds a surface mesh");
  clean(path, &m);

  const Eigen::RowVector3f extent =
      m.vertices.colwise().maxCoeff() - m.vertices.colwise().minCoeff();
  const double largest = extent.maxCoeff();
  std::ostringstream size;
  size << largest;
  // The commands with --unit, named in both warnings below.
  const std::string unit_commands =
      "gears grasp, make-data, synthesize, bench, export and info; obj_mesh_unit in a task";
  if (largest > 2.0) {
    warn(&m, path + ": the mesh is " + size.str() + " m across, read as " + unit_name(unit) +
                 "; if the file is in smaller units, give the unit (--unit cm or mm of " +
                 unit_commands + ") or convert the mesh to metres");
  } else if (largest < 0.005) {
    warn(&m, path + ": the mesh is only " + size.str() + " m across, read as " + unit_name(unit) +
                 "; if the file is in larger units, give the unit (--unit of " + unit_commands +
                 ") or convert the mesh to metres");
  }
  return m;
}

bool is_mesh_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  for (const char* m : {".obj", ".ply", ".stl", ".off", ".gltf", ".glb"}) {
    if (ext == m) return true;
  }
  return false;
}

std::string object_name_of_mesh(const std::string& path) {
  const auto generic = [](const std::string& name, std::initializer_list<const char*> names) {
    return std::any_of(names.begin(), names.end(), [&](const char* n) { return name == n; });
  };
  fs::path p = fs::absolute(fs::path(path)).lexically_normal();
  const std::string stem = p.stem().string();
  if (!generic(stem, {"textured", "nontextured", "model", "model_normalized", "mesh"})) return stem;
  for (p = p.parent_path(); p.has_filename(); p = p.parent_path())
    if (!generic(p.filename().string(),
                 {"google_16k", "google_64k", "google_512k", "poisson", "tsdf", "models"}))
      return p.filename().string();
  return stem;
}

void write_mesh(const std::string& path, const Points& vertices, const Faces& faces) {
  const std::string ext = lower_extension(path);
  GEARS_CHECK(ext == ".obj" || ext == ".ply", path, ": cannot write meshes as '", ext,
              "'; use a .obj or .ply file name");
  check_mesh_arrays(path, vertices, faces);
  AtomicFile file(path);
  if (ext == ".obj") {
    write_obj(file.stream(), vertices, faces);
  } else {
    write_ply(file.stream(), vertices, faces);
  }
  file.commit();
}

}  // namespace gears
