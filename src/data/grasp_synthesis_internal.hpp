/// @file
/// @brief Internals of static grasp synthesis shared by its two sources: the hand's contact
/// regions and the batched LibTorch optimiser.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "gears/data/grasp_synthesis.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/sdf_grid.hpp"

namespace gears::detail {

/// Target parts of a grasp: the five fingers in FingerBit order, then the palm.
constexpr int kGraspParts = 6;
constexpr int kPalmPart = 5;

/// What the synthesis needs to know about a hand, computed once.
struct GraspHandInfo {
  std::vector<int> vertex_finger;  ///< #V, vertex_fingers(hand)
  /// Contact-candidate vertices of each part: the palmar side of each distal phalanx, and
  /// the palm's inner face.
  std::array<std::vector<int>, kGraspParts> candidates;
  /// Power-grasp candidates of each finger: the palmar side of all three phalanges.
  std::array<std::vector<int>, kNumFingers> whole_finger;
  std::vector<int> sample;          ///< vertices of the penetration term (includes every candidate)
  Vec3 palm_centre = Vec3::Zero();  ///< rest position of the palm's centre (β = 0)
  Eigen::VectorXf mean_pose;        ///< 45, the relaxed pose of the pose prior
};

/// Builds GraspHandInfo for a right hand. sample_vertices bounds the penetration sample.
GraspHandInfo analyse_hand(const HandModel& hand, int sample_vertices);

/// The start of one candidate.
struct GraspInit {
  Mat3 rotation = Mat3::Identity();  ///< global orientation R0
  Vec3 transl = Vec3::Zero();
  Eigen::VectorXf pose;                      ///< 45
  Eigen::VectorXf betas;                     ///< #S
  std::array<float, kGraspParts> targets{};  ///< 1 for the parts to bring into contact
  bool power = false;  ///< fingers touch anywhere on their palmar side, not just the pads
};

/// The end of one candidate.
struct GraspResult {
  Vec3 orient = Vec3::Zero();  ///< axis-angle
  Vec3 transl = Vec3::Zero();
  Eigen::VectorXf pose;  ///< 45
};

/// Optimises batches of candidates against one object's SDF grid (Adam, two stages).
class GraspOptimizer {
 public:
  /// `support_z`: height of the support plane (−∞: none).
  GraspOptimizer(const HandModel& hand, const GraspHandInfo& info, const SdfGrid& sdf,
                 const GraspSynthesisOptions& options, float support_z);
  ~GraspOptimizer();
  std::vector<GraspResult> run(const std::vector<GraspInit>& inits);

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// The grasp an optimised candidate ended in (hand parameters only; no quality yet).
StaticGrasp grasp_of(const GraspResult& result, const GraspInit& init, const std::string& object,
                     const std::string& side);

/// One object made ready for grasp optimisation, and the acceptance rule of its results:
/// what synthesize_grasps and transfer_grasps share.
class GraspScene {
 public:
  /// Analyses `hand` (a right hand), builds `object`'s SDF grid (options.sdf_pitch, else
  /// 2.5 mm) and the optimiser. `object` must outlive the scene.
  GraspScene(const HandModel& hand, const TriangleMesh& object,
             const GraspSynthesisOptions& options);

  /// Measures `g` (hand parameters set) on the final hand mesh and applies options.acceptance
  /// and the support-plane rules; counts a rejection's reason in `st`. An accepted grasp gets
  /// its quality figures and, when `joints` is given, its 21 joints.
  bool accept(StaticGrasp& g, GraspSynthesisStats& st, Points* joints = nullptr) const;

  const HandModel& hand;
  const GraspSynthesisOptions& options;
  const GraspHandInfo info;
  const MeshQuery query;
  const float extent;     ///< largest side of the object's bounding box, m
  const float support_z;  ///< the support plane (−∞: none)
  const SdfGrid grid;
  GraspOptimizer optimizer;

 private:
  Eigen::VectorXf m_reach_pose;
};

}  // namespace gears::detail
