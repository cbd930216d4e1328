/// @file
/// @brief Animated binary glTF 2.0 (.glb) export of a hand–object clip: rigid objects, deforming
/// hands (morph targets, one per frame) and joint markers, with per-frame figures in `extras`.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gears/core/transform.hpp"
#include "gears/core/types.hpp"

namespace gears {

/// Linear RGBA colour, each channel in [0, 1]. Alpha < 1 makes the material blended.
using Rgba = Eigen::Vector4f;

/// Per-frame contact on an object's template vertices, stored sparsely: for frame t the
/// vertices `indices[t]` have the values `values[t]` (in [0, 1]; 1 = in contact). The viewer
/// draws them as a heat map on the object.
struct VertexContactTrack {
  std::vector<std::vector<int32_t>> indices;  ///< T lists of vertex indices
  std::vector<std::vector<float>> values;     ///< T lists, same lengths as `indices`
};

/// A rigid mesh (an object) moved by one rigid transform per frame.
struct RigidMeshTrack {
  std::string name = "object";
  Points vertices;  ///< #N by 3 template vertices, object frame, metres
  Faces faces;      ///< #M by 3
  Rgba color = Rgba(0.75f, 0.75f, 0.78f, 1.0f);
  std::vector<RigidTransform> poses;  ///< T poses: world = R · template + t
  VertexContactTrack contact;         ///< optional (empty, or T frames)
};

/// A mesh whose vertices move freely per frame (a hand: ground truth or prediction).
struct DeformingMeshTrack {
  std::string name = "hand";
  Faces faces;         ///< #F by 3
  MatrixXfR vertices;  ///< #T by 3V: frame t's vertices, flattened x,y,z
  Rgba color = Rgba(0.93f, 0.72f, 0.60f, 1.0f);
};

/// Points moving per frame (e.g. the 21 hand joints), drawn as small spheres.
struct PointTrack {
  std::string name = "joints";
  MatrixXfR points;       ///< #T by 3J: frame t's points, flattened x,y,z
  float radius = 0.004f;  ///< sphere radius, metres
  Rgba color = Rgba(0.15f, 0.35f, 0.95f, 1.0f);
};

/// Everything one .glb holds. Every track must have the same number of frames T ≥ 1.
struct AnimatedScene {
  double fps = 30.0;
  bool z_up = true;  ///< world up is +z (DESIGN §3): a root rotation turns it into glTF's +y
  std::vector<RigidMeshTrack> objects;
  std::vector<DeformingMeshTrack> hands;
  std::vector<PointTrack> markers;
  /// Per-frame scalar figures shown by the viewer, e.g. {"penetration_depth_mm", T values}.
  std::map<std::string, std::vector<double>> figures;

  /// The common frame count; throws gears::Error naming the track whose length differs.
  int num_frames() const;
};

/// Options of write_glb.
struct GltfExportOptions {
  /// Interpolation of the hand's morph weights: true = LINEAR (vertices blend linearly between
  /// frames, smooth in slow motion), false = STEP (exactly the stored frames only).
  bool linear_hands = true;
  std::string generator = "gears";
};

/// Writes `scene` as a binary glTF 2.0 file at `path` (temporary file, then rename).
///
/// Layout: one root node "gears_root" (rotation −90° about x when z_up, so that +z becomes
/// +y); under it one node per object (translation/rotation animated), one node per hand (a
/// mesh whose base shape is frame 0 and whose morph target k−1 holds frame k's displacement;
/// the weights are one-hot per frame) and one group per marker track (one sphere node per
/// point, translation animated). One animation named "gears" holds every channel, keyed at
/// t = frame / fps. Node extras carry {"gears": {"role": "object"|"hand"|"markers", ...}};
/// the scene extras carry {"gears": {"fps", "num_frames", "figures"}} and each object node
/// its sparse contact track.
/// Throws gears::Error on inconsistent tracks (lengths, indices, non-finite values).
void write_glb(const AnimatedScene& scene, const std::string& path,
               const GltfExportOptions& options = {});

}  // namespace gears
