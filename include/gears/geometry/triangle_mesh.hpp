/// @file
/// @brief TriangleMesh: vertices and faces with the derived quantities geometry code needs.
#pragma once

#include <string>

#include "gears/core/transform.hpp"
#include "gears/core/types.hpp"
#include "gears/io/mesh_io.hpp"

namespace gears {

struct Sequence;

/// An indexed triangle mesh in metres. Faces are counter-clockwise seen from outside, so the
/// right-hand normal points out. Derived quantities are computed on demand, not cached, so the
/// public members can be edited freely.
struct TriangleMesh {
  /// #V by 3 vertex positions.
  Points vertices;
  /// #F by 3 vertex indices into `vertices`.
  Faces faces;

  TriangleMesh() = default;
  TriangleMesh(Points v, Faces f) : vertices(std::move(v)), faces(std::move(f)) {}

  /// Loads a mesh file through read_mesh (OBJ, PLY, STL, OFF, glTF; merged, welded by position,
  /// degenerate faces removed), converted to metres from unit. read_mesh logs its warnings.
  /// Throws gears::Error when the file is missing, unreadable or holds no triangles.
  static TriangleMesh load(const std::string& path, LengthUnit unit = LengthUnit::kMetre);
  /// The object mesh of a sequence (read_sequence_mesh: embedded, else its obj_mesh file in
  /// obj_mesh_unit), validated; `sequence_path` is the file obj_mesh is relative to.
  static TriangleMesh of_sequence(const std::string& sequence_path, const Sequence& seq);

  int num_vertices() const { return static_cast<int>(vertices.rows()); }
  int num_faces() const { return static_cast<int>(faces.rows()); }
  bool empty() const { return faces.rows() == 0; }

  /// Throws gears::Error when a face index is out of range (what checks a mesh from outside).
  void validate() const;

  /// #F by 3 unit face normals (zero rows for degenerate faces).
  Points face_normals() const;
  /// #V by 3 unit vertex normals: the area-weighted mean of the adjacent face normals.
  Points vertex_normals() const;
  /// #F face areas in m².
  Eigen::VectorXf face_areas() const;
  /// Sum of the face areas in m² (accumulated in double).
  double total_area() const;
  /// Axis-aligned bounding box of the vertices (empty box for an empty mesh).
  Eigen::AlignedBox3f bounding_box() const;
  /// Side lengths of the bounding box (zero for an empty mesh).
  Vec3 extent() const;

  /// Number of edges used by exactly one face (by vertex index: weld_vertices first if the
  /// file split vertices at texture seams).
  int open_edge_count() const;
  /// Number of edges used by more than two faces.
  int non_manifold_edge_count() const;
  /// Number of interior edges whose two faces traverse them in the same direction, i.e. the
  /// orientation flips there.
  int inconsistent_edge_count() const;
  /// True when every edge has exactly two faces (closed, edge-manifold).
  bool is_watertight() const;

  /// Signed volume in m³ by the divergence theorem: Σ_f v0·(v1×v2)/6. Positive for a closed
  /// outward-oriented mesh; meaningless for open meshes.
  double volume() const;

  /// The mesh with every vertex moved by T (faces unchanged: a rigid motion keeps orientation).
  TriangleMesh transformed(const RigidTransform& T) const;
};

}  // namespace gears
