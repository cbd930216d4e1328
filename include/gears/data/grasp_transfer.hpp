/// @file
/// @brief Grasps carried over to a resized object: the paper's augmentation of its training
/// set "by transferring grasps to objects of varying sizes, following [49]" (§4.1).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gears/data/grasp_synthesis.hpp"
#include "gears/data/static_grasp.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/hand_model.hpp"

namespace gears {

/// `object` scaled by `scale` about the centre of its bounding box's bottom face, so that it
/// still rests on the same support plane (the template frame's z is up). Throws for scale ≤ 0.
TriangleMesh scale_object(const TriangleMesh& object, float scale);

/// A resized object and the grasps that were carried over to it.
struct GraspTransfer {
  TriangleMesh object;              ///< scale_object(source, scale)
  std::vector<StaticGrasp> grasps;  ///< the accepted transfers, in the order of their sources
  std::vector<int> source_grasp;    ///< for each, the index of the grasp it came from
};

/// Carries each right-hand grasp of `source` over to scale_object(source, scale). The hand
/// is first moved so that its contact anchor — the centroid of the fingertips touching the
/// source (and the palm's centre for a power grasp) — keeps its offset from the nearest
/// surface point, whose place scales with the object; then wrist and fingers are optimised
/// again with synthesize_grasps' energy, the touching fingers (and the palm of a power grasp)
/// being the parts to bring into contact, and each result must pass the same acceptance
/// checks (`options.acceptance`, the support plane). `stats` counts tries and rejections.
/// Deterministic for a seed at a fixed torch thread count. Throws gears::Error for an empty
/// object, a left-hand grasp or a scale ≤ 0.
GraspTransfer transfer_grasps(const HandModel& hand, const std::vector<StaticGrasp>& grasps,
                              const TriangleMesh& source, float scale, const std::string& name,
                              const GraspSynthesisOptions& options, uint64_t seed,
                              GraspSynthesisStats* stats = nullptr);

}  // namespace gears
