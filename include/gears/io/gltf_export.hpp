/// @file
/// @brief Animated binary glTF 2.0 (.glb) export of a hand–object clip: rigid objects, deforming
/// hands (morph targets, one per frame) or skinned hand rigs, and joint markers, with per-frame
/// figures in `extras`.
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

/// A hand as a skinned rig (a glTF skin): a tree of joints animated by their local rotations
/// and the root's translation, the mesh bound to it by linear blend skinning with four joints
/// per vertex, which every glTF tool plays. Animators can edit its poses; it stores #J
/// rotations a frame where a DeformingMeshTrack stores every vertex. Posed vertex (paper Eq. 4,
/// MANO's kinematics): Σ_i w_i (G_j (x − J_j) + t_j) + transl over its influences j = joint
/// ids, with G_0 = R_0, t_0 = J_0, G_k = G_parent R_k, t_k = t_parent + G_parent (J_k − J_parent).
struct SkinnedHandTrack {
  using Influences = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
  using InfluenceWeights = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;
  std::string name = "hand";
  std::string side = "right";  ///< the hand's side, recorded for gears task to read back
  Eigen::VectorXf betas;       ///< the hand's shape (#S, or empty), recorded likewise
  Points rest_vertices;        ///< #V by 3: the hand at zero pose, metres
  Faces faces;                 ///< #F by 3
  Points rest_joints;          ///< #J by 3: the joints at zero pose
  std::vector<int> parents;    ///< #J: −1 for the root, joint 0; every parent < its child
  std::vector<std::string> joint_names;  ///< #J names, or empty (joint_0, joint_1, …)
  Influences joint_ids;                  ///< #V by 4 joints of each vertex (0 where unused)
  InfluenceWeights joint_weights;        ///< #V by 4, each row sums to 1; a joint weighs once
  MatrixXfR rotations;                   ///< #T by 3J: local axis-angle of every joint
  Points translation;                    ///< #T by 3: added to every joint and vertex
  Rgba color = Rgba(0.93f, 0.72f, 0.60f, 1.0f);

  int num_frames() const { return static_cast<int>(rotations.rows()); }
  /// Frame t's posed vertices, #V by 3: what a glTF player shows at t = frame / fps.
  Points skin(int frame) const;
  /// Checks shapes, the tree and the weights; throws gears::Error naming the track.
  void validate() const;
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
  std::vector<SkinnedHandTrack> rigs;  ///< hands as skinned rigs (gears export --rig)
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
/// point, translation animated). A rig's joints are nodes under the root (rotations animated,
/// and the root joint's translation), its skinned mesh a node of the scene's own (a skinned
/// mesh is placed by its joints alone), with extras role "hand" and "rig": true. One animation
/// named "gears" holds every channel, keyed at t = frame / fps. Node extras carry {"gears":
/// {"role": "object"|"hand"|"markers", ...}}; the scene extras carry {"gears": {"fps",
/// "num_frames", "figures"}} and each object node its sparse contact track. Throws gears::Error on
/// inconsistent tracks (lengths, indices, non-finite values).
void write_glb(const AnimatedScene& scene, const std::string& path,
               const GltfExportOptions& options = {});

}  // namespace gears
