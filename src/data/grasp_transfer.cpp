/// @file
/// @brief Grasp transfer to a resized object (paper §4.1, after TOCH [49]): move the hand with
/// the scaled contact, then re-optimise it against the new surface and check it again.
#include "gears/data/grasp_transfer.hpp"

#include <torch/torch.h>

#include <chrono>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/grasp_quality.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/hand/pose_hand.hpp"
#include "grasp_synthesis_internal.hpp"

namespace gears {

namespace {

/// The centre of the bounding box's bottom face: the fixed point of scale_object.
Vec3 resting_centre(const TriangleMesh& object) {
  const Vec3 lo = object.vertices.colwise().minCoeff().transpose();
  const Vec3 hi = object.vertices.colwise().maxCoeff().transpose();
  return Vec3(0.5f * (lo.x() + hi.x()), 0.5f * (lo.y() + hi.y()), lo.z());
}

/// The start of one transfer: the grasp with its parts in contact as targets, the hand moved
/// by how much the scaling moves the surface under its contact anchor.
detail::GraspInit transfer_init(const HandModel& hand, const detail::GraspHandInfo& info,
                                const MeshQuery& source, const GraspSynthesisOptions& options,
                                const StaticGrasp& g, const Vec3& centre, float scale) {
  const PosedHand posed = pose_hand(hand, grasp_hand_pose(g));
  const uint8_t touching =
      finger_contacts(source, posed.verts, info.vertex_finger, options.quality.contact_threshold);
  detail::GraspInit in;
  in.rotation = axis_angle_to_matrix(g.orient.cast<double>()).cast<float>();
  in.pose = g.pose;
  in.betas = g.betas.size() == hand.num_betas() ? g.betas : Eigen::VectorXf::Zero(hand.num_betas());
  in.power = g.type == "power";
  in.targets.fill(0.0f);
  Vec3 anchor = Vec3::Zero();
  int count = 0;
  for (int f = 0; f < kNumFingers; ++f)
    if (touching & (1u << f)) {
      in.targets[static_cast<size_t>(f)] = 1.0f;
      anchor += posed.joints.row(kTipJoints[f]).transpose(), ++count;
    }
  if (in.power) {
    in.targets[detail::kPalmPart] = 1.0f;
    for (int v : info.candidates[detail::kPalmPart])
      anchor += posed.verts.row(v).transpose(), ++count;
  }
  if (count == 0) {  // nothing touches: the grasp's own targets are unknown, use the thumb's
    in.targets[0] = in.targets[1] = in.targets[2] = 1.0f;
    anchor = posed.joints.row(kTipJoints[0]).transpose(), count = 1;
  }
  anchor /= static_cast<float>(count);
  const Vec3 p = source.closest_point(anchor).point;
  const Vec3 moved = centre + scale * (p - centre);
  in.transl = g.transl + (moved - p);
  return in;
}

}  // namespace

TriangleMesh scale_object(const TriangleMesh& object, float scale) {
  GEARS_CHECK(scale > 0, "scale_object: the scale must be positive, got ", scale);
  GEARS_CHECK(object.vertices.rows() > 0, "scale_object: the object has no vertices");
  const Vec3 c = resting_centre(object);
  Points v = object.vertices;
  v.rowwise() -= c.transpose();
  v *= scale;
  v.rowwise() += c.transpose();
  return TriangleMesh(v, object.faces);
}

GraspTransfer transfer_grasps(const HandModel& hand, const std::vector<StaticGrasp>& grasps,
                              const TriangleMesh& source, float scale, const std::string& name,
                              const GraspSynthesisOptions& options, uint64_t seed,
                              GraspSynthesisStats* stats) {
  GEARS_CHECK(!source.empty(), "grasp transfer: object '", name, "' has no faces");
  GEARS_CHECK(scale > 0, "grasp transfer: the scale for '", name, "' must be positive, got ",
              scale);
  for (const StaticGrasp& g : grasps)
    GEARS_CHECK(g.side == "right", "grasp transfer: grasp of '", g.object,
                "' is a left hand; mirror it first (mirror_grasp)");
  using Clock = std::chrono::steady_clock;
  GraspSynthesisStats st;
  GraspTransfer out;
  out.object = scale_object(source, scale);
  if (grasps.empty()) {
    if (stats) *stats = st;
    return out;
  }
  torch::manual_seed(seed);
  const Vec3 centre = resting_centre(source);
  detail::GraspScene after(hand, out.object, options);
  std::vector<detail::GraspInit> inits;
  {
    const MeshQuery before(source);
    for (const StaticGrasp& g : grasps)
      inits.push_back(transfer_init(hand, after.info, before, options, g, centre, scale));
  }
  const auto t0 = Clock::now();
  const std::vector<detail::GraspResult> results = after.optimizer.run(inits);
  const auto t1 = Clock::now();
  for (size_t i = 0; i < results.size(); ++i) {
    ++st.tried;
    StaticGrasp g = detail::grasp_of(results[i], inits[i], name, hand.side);
    g.type = grasps[i].type;
    if (!after.accept(g, st)) continue;
    out.grasps.push_back(std::move(g));
    out.source_grasp.push_back(static_cast<int>(i));
  }
  st.optimise_seconds = std::chrono::duration<double>(t1 - t0).count();
  st.check_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  if (stats) *stats = st;
  return out;
}

}  // namespace gears
