/// @brief Static grasp synthesis: the hand's contact regions, candidate sampling around the
/// object, exact acceptance checks and deduplication (the optimiser is in
/// grasp_synthesis_optim.cpp).
#include "gears/data/grasp_synthesis.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "gears/core/error.hpp"
#include "gears/core/rotation.hpp"
#include "gears/data/sequence_synthesis.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/sample_surface.hpp"
#include "grasp_synthesis_internal.hpp"

namespace gears {

namespace detail {

namespace {

constexpr std::array<int, kNumFingers> kDistalJoint = {15, 3, 6, 12, 9};  // FingerBit order

int dominant_joint(const HandModel& hand, int v) {
  int k = 0;
  hand.weights.row(v).maxCoeff(&k);
  return k;
}

}  // namespace

GraspHandInfo analyse_hand(const HandModel& hand, int sample_vertices) {
  GEARS_CHECK(hand.side == "right",
              "grasp synthesis: needs a right hand (mirror the grasps "
              "for a left one), got side '",
              hand.side, "'");
  GraspHandInfo info;
  info.vertex_finger = vertex_fingers(hand);
  const int V = hand.num_verts();
  const Points normals = TriangleMesh(hand.v_template, hand.faces).vertex_normals();
  const Points skel = rest_skeleton(hand, Eigen::VectorXf());
  // In the rest pose the palm faces −y (DESIGN §3): the palmar side of every phalanx too.
  const Vec3 palmar(0, -1, 0);
  for (int f = 0; f < kNumFingers; ++f) {
    const int j = kDistalJoint[f];
    const Vec3 a = skel.row(j).transpose(), b = skel.row(kTipJoints[f]).transpose();
    const Vec3 bone = (b - a).normalized();
    // The pad: the palmar side, less the part along the bone (the nail end stays out).
    const Vec3 pad = (palmar - palmar.dot(bone) * bone).normalized();
    for (int v = 0; v < V; ++v) {
      const int k = dominant_joint(hand, v);
      if (k == 0 || joint_finger(k) != f) continue;
      const Vec3 n = normals.row(v).transpose();
      if (k == j && n.dot(pad) > 0.5f) info.candidates[f].push_back(v);
      // The other phalanges: palmar side in the rest pose (their bones run along −x, the
      // thumb's are tilted, so its pad direction serves).
      if (n.dot(f == 0 ? pad : palmar) > 0.5f) info.whole_finger[f].push_back(v);
    }
    if (info.candidates[f].empty()) info.candidates[f].push_back(hand.tip_vertex_ids[f]);
    if (info.whole_finger[f].empty()) info.whole_finger[f] = info.candidates[f];
  }
  // The palm's inner face: wrist-dominated vertices facing −y between the wrist and the
  // knuckles.
  const float knuckle_x = 0.25f * (skel(1, 0) + skel(4, 0) + skel(7, 0) + skel(10, 0));
  const float wrist_x = skel(0, 0);
  Vec3 centre = Vec3::Zero();
  for (int v = 0; v < V; ++v) {
    if (dominant_joint(hand, v) != 0 || normals.row(v).dot(palmar) < 0.8f) continue;
    const float x = hand.v_template(v, 0);
    const float t = (x - wrist_x) / (knuckle_x - wrist_x);
    if (t < 0.25f || t > 0.95f) continue;
    info.candidates[kPalmPart].push_back(v);
    centre += hand.v_template.row(v).transpose();
  }
  GEARS_CHECK(!info.candidates[kPalmPart].empty(),
              "grasp synthesis: the hand has no palm vertices facing −y (is it a right hand in "
              "MANO's axes?)");
  info.palm_centre = centre / static_cast<float>(info.candidates[kPalmPart].size());

  std::vector<char> in(V, 0);
  const int stride = std::max(1, V / std::max(1, sample_vertices));
  for (int v = 0; v < V; v += stride) in[v] = 1;
  for (const auto& c : info.candidates)
    for (int v : c) in[v] = 1;
  for (const auto& c : info.whole_finger)
    for (int v : c) in[v] = 1;
  for (int v = 0; v < V; ++v)
    if (in[v]) info.sample.push_back(v);

  info.mean_pose = Eigen::VectorXf::Zero(45);
  if (hand.has_pca()) {
    info.mean_pose = hand.hands_mean;
  } else {
    // Relaxed: fingers slightly curled, thumb in the middle of its range.
    for (int mcp : {1, 4, 7, 10}) {
      info.mean_pose[3 * (mcp - 1) + 2] = 0.3f;
      info.mean_pose[3 * mcp + 2] = 0.35f;
      info.mean_pose[3 * (mcp + 1) + 2] = 0.25f;
    }
    if (hand.has_joint_limits())
      for (int r = 36; r < 45; ++r)
        info.mean_pose[r] = 0.5f * (hand.joint_limits(r, 0) + hand.joint_limits(r, 1));
  }
  return info;
}

}  // namespace detail

namespace {

using detail::GraspInit;
using detail::kGraspParts;
using detail::kPalmPart;

/// Uniform [0, 1) from the generator's 53 high bits (portable, unlike std distributions).
double uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}
float uniform(std::mt19937_64& rng, float a, float b) {
  return a + (b - a) * static_cast<float>(uniform(rng));
}
float normal(std::mt19937_64& rng) {
  const double u1 = std::max(uniform(rng), 1e-300), u2 = uniform(rng);
  return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
}

/// The wrist rotation that turns the palm (−y at rest) towards −n, the fingers (−x at rest)
/// along a direction ⊥ n at angle `roll`.
Mat3 approach_rotation(const Vec3& n, float roll) {
  const Vec3 helper = std::abs(n.z()) < 0.9f ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  const Vec3 u1 = n.cross(helper).normalized(), u2 = n.cross(u1);
  const Vec3 fingers = std::cos(roll) * u1 + std::sin(roll) * u2;
  Mat3 R;
  R.col(0) = -fingers;
  R.col(1) = n;
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

/// One start drawn at random; `lowest` is the z of its lowest vertex (object frame).
GraspInit sample_init(const HandModel& hand, const detail::GraspHandInfo& info,
                      const SurfaceSamples& surface, const std::vector<int>& usable,
                      const GraspSynthesisOptions& o, float object_extent, std::mt19937_64& rng,
                      bool& precision, float& lowest) {
  GraspInit in;
  precision = uniform(rng) < o.precision_fraction;
  in.power = !precision;
  in.targets.fill(0.0f);
  in.targets[0] = in.targets[1] = in.targets[2] = 1.0f;  // thumb, index, middle
  if (precision) {
    if (object_extent >= o.four_finger_extent) in.targets[3] = 1.0f;  // ring
  } else {
    in.targets[3] = in.targets[4] = in.targets[kPalmPart] = 1.0f;
  }

  in.pose = Eigen::VectorXf::Zero(45);
  // Fingers (FingerBit 1–4 ↔ MANO knuckles 1, 4, 10, 7): flexion about z, a little spread.
  constexpr std::array<int, 5> kKnuckle = {13, 1, 4, 10, 7};
  // A value of the range [a, b]: its middle, give or take preshape_jitter of its width.
  const auto preshape = [&](float a, float b) {
    return 0.5f * (a + b) + o.preshape_jitter * uniform(rng, -0.5f, 0.5f) * (b - a);
  };
  for (int f = 1; f < kNumFingers; ++f) {
    const int mcp = kKnuckle[f];
    float a, b, c;
    if (!precision) {
      a = preshape(0.15f, 0.45f), b = preshape(0.2f, 0.5f), c = preshape(0.1f, 0.3f);
    } else if (in.targets[f] > 0) {
      a = preshape(0.2f, 0.5f), b = preshape(0.1f, 0.4f), c = preshape(0.05f, 0.2f);
    } else {  // curled out of the way
      a = preshape(0.9f, 1.2f), b = preshape(1.1f, 1.4f), c = preshape(0.7f, 0.9f);
    }
    in.pose[3 * (mcp - 1) + 1] = preshape(-0.1f, 0.1f);
    in.pose[3 * (mcp - 1) + 2] = a;
    in.pose[3 * mcp + 2] = b;
    in.pose[3 * (mcp + 1) + 2] = c;
  }
  if (hand.has_joint_limits()) {
    // Thumb opposed to the fingers: the first CMC component (palmar abduction) high, the rest
    // mid-range, which puts the open hand's thumb tip 5–8 cm in front of the palm.
    for (int r = 36; r < 45; ++r) {
      const float lo = hand.joint_limits(r, 0), hi = hand.joint_limits(r, 1);
      const float f = r == 36  ? preshape(0.6f, 0.8f)
                      : r < 39 ? preshape(0.4f, 0.6f)
                               : preshape(0.2f, 0.5f);
      in.pose[r] = lo + f * (hi - lo);
    }
  }
  in.betas = Eigen::VectorXf::Zero(hand.num_betas());
  if (o.betas_std > 0)
    for (int i = 0; i < in.betas.size(); ++i) in.betas[i] = o.betas_std * normal(rng);

  const int s = usable[std::min(
      usable.size() - 1, static_cast<size_t>(uniform(rng) * static_cast<double>(usable.size())))];
  const Vec3 p = surface.points.row(s).transpose();
  const Vec3 n = surface.normals.row(s).transpose();
  in.rotation = approach_rotation(n, uniform(rng, 0.0f, static_cast<float>(2 * M_PI)));

  // Anchor (hand frame, before the global rotation): the palm centre for a power grasp, the
  // target fingertips' centroid for a precision grasp; placed a little off the surface.
  HandPose hp;
  hp.betas = in.betas;
  hp.theta.bottomRows(15) =
      Eigen::Map<const Eigen::Matrix<float, 15, 3, Eigen::RowMajor>>(in.pose.data());
  const PosedHand posed = pose_hand(hand, hp);
  const Vec3 wrist = posed.joints.row(0).transpose();
  Vec3 anchor = Vec3::Zero();
  float offset;
  if (precision) {
    int count = 0;
    for (int f = 0; f < 4; ++f)
      if (in.targets[f] > 0) anchor += posed.joints.row(kTipJoints[f]).transpose(), ++count;
    anchor /= static_cast<float>(count);
    offset = uniform(rng, 0.0f, 0.01f);
  } else {
    for (int v : info.candidates[kPalmPart]) anchor += posed.verts.row(v).transpose();
    anchor /= static_cast<float>(info.candidates[kPalmPart].size());
    offset = uniform(rng, 0.005f, 0.025f);
  }
  in.transl = p + offset * n - in.rotation * (anchor - wrist) - wrist;
  // World vertex = R (v − wrist) + wrist + transl = R (v − anchor) + p + offset n.
  const Vec3 shift = p + offset * n - in.rotation * anchor;
  lowest = ((posed.verts * in.rotation.transpose()).col(2).array() + shift.z()).minCoeff();
  return in;
}

/// A start whose hand is wholly support_margin above the support plane: the first of up to
/// support_tries draws that is, else the highest of them (the energy's support term then
/// lifts it).
GraspInit sample_supported_init(const HandModel& hand, const detail::GraspHandInfo& info,
                                const SurfaceSamples& surface, const std::vector<int>& usable,
                                const GraspSynthesisOptions& o, float object_extent,
                                float support_z, std::mt19937_64& rng, bool& precision) {
  GraspInit best;
  float best_low = -std::numeric_limits<float>::infinity();
  const int tries = std::isfinite(support_z) ? std::max(1, o.support_tries) : 1;
  for (int k = 0; k < tries; ++k) {
    bool p = false;
    float low = 0;
    GraspInit in = sample_init(hand, info, surface, usable, o, object_extent, rng, p, low);
    if (k == 0 || low > best_low) best = std::move(in), best_low = low, precision = p;
    if (best_low >= support_z + o.support_margin) break;
  }
  return best;
}

/// Lowest vertex z of the reach's noise-free start: the hand in `reach_pose`, `reach` metres
/// behind the grasp along the negative palm normal (what SequenceSynthesizer starts from).
/// +∞ when reach is 0 (no start check).
float reach_start_lowest(const HandModel& hand, const StaticGrasp& g,
                         const Eigen::VectorXf& reach_pose, float reach) {
  if (reach <= 0) return std::numeric_limits<float>::infinity();
  StaticGrasp start = g;
  start.pose = reach_pose;
  start.transl = g.transl - reach * palm_normal(g.orient);
  return pose_hand(hand, grasp_hand_pose(start)).verts.col(2).minCoeff();
}

}  // namespace

HandPose grasp_hand_pose(const StaticGrasp& grasp) {
  GEARS_CHECK(grasp.pose.size() == 45, "grasp of '", grasp.object, "': pose has ",
              grasp.pose.size(), " values, expected 45");
  return make_hand_pose(grasp.betas, grasp.orient, grasp.pose, grasp.transl);
}

float support_plane_z(const TriangleMesh& object) {
  GEARS_CHECK(object.vertices.rows() > 0, "support plane: the object has no vertices");
  return object.vertices.col(2).minCoeff();
}

float grasp_distance(const HandModel& hand, const StaticGrasp& a, const StaticGrasp& b) {
  const Points ja = pose_hand(hand, grasp_hand_pose(a)).joints;
  const Points jb = pose_hand(hand, grasp_hand_pose(b)).joints;
  return (ja - jb).rowwise().norm().mean();
}

namespace detail {

namespace {

/// The automatic SDF pitch (m): finer than a 12 cm mug's wall, which the earlier rule (the
/// object's extent / 32 within 2.5-5 mm, 3.75 mm for that mug) let fingers pass through, to be
/// rejected by the exact checks afterwards (docs/DATA.md, "SDF pitch and thin walls").
constexpr float kAutoSdfPitch = 0.0025f;

float sdf_pitch_for(const GraspSynthesisOptions& options) {
  return options.sdf_pitch > 0 ? options.sdf_pitch : kAutoSdfPitch;
}

}  // namespace

GraspScene::GraspScene(const HandModel& hand_, const TriangleMesh& object,
                       const GraspSynthesisOptions& options_)
    : hand(hand_),
      options(options_),
      info(analyse_hand(hand_, options_.sample_vertices)),
      query(object),
      extent(object.extent().maxCoeff()),
      support_z(options_.support_plane ? support_plane_z(object)
                                       : -std::numeric_limits<float>::infinity()),
      grid(SdfGrid::build(query, sdf_pitch_for(options_), 0.01f)),
      optimizer(hand_, info, grid, options_, support_z),
      m_reach_pose(mean_hand_pose(hand_)) {}

bool GraspScene::accept(StaticGrasp& g, GraspSynthesisStats& st, Points* joints) const {
  const PosedHand posed = pose_hand(hand, grasp_hand_pose(g));
  const GraspQuality q = measure_grasp(query, TriangleMesh(posed.verts, hand.faces),
                                       info.vertex_finger, options.quality, &options.acceptance);
  if (!options.acceptance.accepts(q)) {
    if (q.penetration_depth >= options.acceptance.max_penetration_depth)
      ++st.rejected_penetration;
    else if (!options.acceptance.accepts_contacts(q.contact_fingers))
      ++st.rejected_contacts;
    else
      ++st.rejected_volume;
    return false;
  }
  if (posed.verts.col(2).minCoeff() < support_z + options.support_clearance ||
      reach_start_lowest(hand, g, m_reach_pose, options.reach_distance) <
          support_z + options.support_clearance) {
    ++st.rejected_support;
    return false;
  }
  ++st.accepted;
  g.penetration_depth = q.penetration_depth;
  g.intersection_volume = q.intersection_volume;
  g.contact_fingers = q.contact_fingers;
  g.stability = q.stability;
  if (joints) *joints = posed.joints;
  return true;
}

StaticGrasp grasp_of(const GraspResult& result, const GraspInit& init, const std::string& object,
                     const std::string& side) {
  StaticGrasp g;
  g.object = object;
  g.side = side;
  g.betas = init.betas;
  g.orient = result.orient;
  g.pose = result.pose;
  g.transl = result.transl;
  return g;
}

}  // namespace detail

std::vector<StaticGrasp> synthesize_grasps(const HandModel& hand, const TriangleMesh& object,
                                           const std::string& name,
                                           const GraspSynthesisOptions& options, uint64_t seed,
                                           const GraspProgress& progress,
                                           GraspSynthesisStats* stats) {
  GEARS_CHECK(!object.empty(), "grasp synthesis: object '", name, "' has no faces");
  GEARS_CHECK(options.batch_size > 0 && options.count >= 0, "grasp synthesis: batch size ",
              options.batch_size, " and count ", options.count, " must be positive");
  GEARS_CHECK(options.preshape_jitter >= 0 && options.preshape_jitter <= 1,
              "grasp synthesis: preshape_jitter must be in [0, 1], got ", options.preshape_jitter);
  using Clock = std::chrono::steady_clock;
  GraspSynthesisStats st;
  std::vector<StaticGrasp> kept;
  std::vector<Points> kept_joints;
  if (options.count == 0) return kept;
  torch::manual_seed(seed);

  detail::GraspScene scene(hand, object, options);
  const SurfaceSamples surface = sample_surface(object, 4096, seed);
  std::vector<int> usable;
  for (int i = 0; i < surface.points.rows(); ++i)
    if (surface.normals(i, 2) >= options.min_approach_z) usable.push_back(i);
  GEARS_CHECK(!usable.empty(), "grasp synthesis: object '", name,
              "' has no surface facing above min_approach_z = ", options.min_approach_z);

  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x6a09e667f3bcc909ull);
  for (int batch = 0; batch < options.max_batches && static_cast<int>(kept.size()) < options.count;
       ++batch) {
    // Few grasps still wanted: a smaller batch (three candidates per missing grasp covers the
    // usual 30–100 % acceptance) instead of optimising a full batch and using a few of it.
    const int missing = options.count - static_cast<int>(kept.size());
    const int batch_size = std::min(options.batch_size, std::max(16, 3 * missing));
    std::vector<GraspInit> inits(static_cast<size_t>(batch_size));
    std::vector<char> precision(inits.size());
    for (size_t i = 0; i < inits.size(); ++i) {
      bool p = false;
      inits[i] = sample_supported_init(hand, scene.info, surface, usable, options, scene.extent,
                                       scene.support_z, rng, p);
      precision[i] = p;
    }
    const auto t0 = Clock::now();
    const std::vector<detail::GraspResult> results = scene.optimizer.run(inits);
    const auto t1 = Clock::now();
    for (size_t i = 0; i < results.size() && static_cast<int>(kept.size()) < options.count; ++i) {
      ++st.tried;
      StaticGrasp g = detail::grasp_of(results[i], inits[i], name, hand.side);
      g.type = precision[i] ? "precision" : "power";
      Points joints;
      if (!scene.accept(g, st, &joints)) continue;
      bool duplicate = false;
      for (const Points& j : kept_joints)
        duplicate = duplicate || (j - joints).rowwise().norm().mean() < options.dedup_distance;
      if (duplicate) {
        ++st.duplicates;
        continue;
      }
      kept.push_back(std::move(g));
      kept_joints.push_back(joints);
    }
    st.optimise_seconds += std::chrono::duration<double>(t1 - t0).count();
    st.check_seconds += std::chrono::duration<double>(Clock::now() - t1).count();
    if (progress) progress(static_cast<int>(kept.size()), st.tried);
  }
  if (stats) *stats = st;
  return kept;
}

}  // namespace gears
