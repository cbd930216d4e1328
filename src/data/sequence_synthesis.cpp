/// @file
/// @brief Sequence synthesis (paper §3.5, Eq. 15–17) plus the hold-and-carry phase.
#include "gears/data/sequence_synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dataset_rng.hpp"
#include "gears/core/error.hpp"
#include "gears/core/joints.hpp"
#include "gears/core/rotation.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/voxelize.hpp"

namespace gears {

namespace {

/// Minimum-jerk time warp (Flash & Hogan 1985): zero velocity and acceleration at both ends,
/// the bell-shaped speed profile of human reaches (peak = 1.875 × mean).
double min_jerk(double u) {
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

Vec3d to_d(const Vec3& v) {
  return v.cast<double>();
}

/// Shaped rest wrist joint J0(β): the pivot of the global orientation.
Vec3 rest_wrist(const HandModel& model, const Eigen::VectorXf& betas) {
  const Points v = shaped_vertices(model, betas);
  return (model.J_regressor.row(0) * v).transpose();
}

}  // namespace

void SequenceSynthesisOptions::validate() const {
  GEARS_CHECK(fps > 0, "sequence synthesis: fps must be positive, got ", fps);
  GEARS_CHECK(approach_frames >= 2, "sequence synthesis: approach_frames must be at least 2, got ",
              approach_frames);
  GEARS_CHECK(carry_frames >= 0, "sequence synthesis: carry_frames must be ≥ 0, got ",
              carry_frames);
  GEARS_CHECK(reach_speed >= 0, "sequence synthesis: reach_speed must be ≥ 0 m/s, got ",
              reach_speed);
  GEARS_CHECK(pose_noise >= 0 && orient_noise >= 0,
              "sequence synthesis: noise σ must be ≥ 0, got pose ", pose_noise, ", orient ",
              orient_noise);
  GEARS_CHECK(max_intersection_volume >= 0,
              "sequence synthesis: max_intersection_volume must be ≥ 0 m³");
  GEARS_CHECK(voxel_pitch > 0, "sequence synthesis: voxel_pitch must be positive, got ",
              voxel_pitch);
  GEARS_CHECK(lift_min >= 0 && lift_max >= lift_min,
              "sequence synthesis: need 0 ≤ lift_min ≤ lift_max, got ", lift_min, ", ", lift_max);
  GEARS_CHECK(max_tilt >= 0 && max_shift >= 0 && max_yaw >= 0 && place_radius >= 0,
              "sequence synthesis: carry and placement ranges must be ≥ 0");
}

std::string sequence_reject_name(SequenceReject r) {
  switch (r) {
    case SequenceReject::kNone:
      return "accepted";
    case SequenceReject::kStartInContact:
      return "start_in_contact";
    case SequenceReject::kIntersection:
      return "intersection";
    case SequenceReject::kBelowTable:
      return "below_table";
  }
  return "unknown";
}

void move_hand_rigidly(const RigidTransform& move, const Vec3& rest_wrist_joint, Vec3& orient,
                       Vec3& transl) {
  const Mat3d R = move.R * axis_angle_to_matrix(to_d(orient));
  orient = matrix_to_axis_angle(R).cast<float>();
  const Vec3d J0 = to_d(rest_wrist_joint);
  transl = (move.R * (J0 + to_d(transl)) + move.t - J0).cast<float>();
}

Vec3 palm_normal(const Vec3& orient) {
  return (axis_angle_to_matrix(to_d(orient)) * Vec3d(0, -1, 0)).cast<float>();
}

Eigen::VectorXf mean_hand_pose(const HandModel& model) {
  if (model.hands_mean.size() == 45) return model.hands_mean;
  Eigen::VectorXf p = Eigen::VectorXf::Zero(45);
  // Joints 1–12 (index, middle, pinky, ring) flex about +z: that curls a −x finger towards the
  // palm (−y) in the rest frame. The thumb (13–15) stays straight.
  for (int k = 0; k < 12; ++k) p[3 * k + 2] = 0.15f;
  return p;
}

HandPose relaxed_hand_pose(const HandModel& model, const Eigen::VectorXf& betas) {
  return make_hand_pose(betas, Vec3::Zero(), mean_hand_pose(model), Vec3::Zero());
}

struct SequenceSynthesizer::Impl {
  HandModel model;
  SequenceSynthesisOptions options;
  MeshQuery object;
  Eigen::AlignedBox3f object_box;
  Vec3 centroid;  ///< template-frame bounding-box centre, the pivot of the carry
  Impl(const HandModel& m, const TriangleMesh& mesh, SequenceSynthesisOptions o)
      : model(m), options(std::move(o)), object(mesh), object_box(mesh.bounding_box()) {
    centroid = object_box.center();
  }
};

SequenceSynthesizer::SequenceSynthesizer(const HandModel& model, const TriangleMesh& object,
                                         SequenceSynthesisOptions options) {
  options.validate();
  GEARS_CHECK(!object.empty(), "sequence synthesis: the object mesh has no faces");
  m_impl = std::make_unique<Impl>(model, object, std::move(options));
}

SequenceSynthesizer::~SequenceSynthesizer() = default;
SequenceSynthesizer::SequenceSynthesizer(SequenceSynthesizer&&) noexcept = default;
SequenceSynthesizer& SequenceSynthesizer::operator=(SequenceSynthesizer&&) noexcept = default;

const SequenceSynthesisOptions& SequenceSynthesizer::options() const {
  return m_impl->options;
}

double SequenceSynthesizer::min_distance(const Points& hand_verts) const {
  const Eigen::VectorXf d = m_impl->object.unsigned_distance_batch(hand_verts);
  const double dmin = d.minCoeff();
  // A connected hand whose vertices all stay farther than a voxel from the surface is either
  // wholly outside or wholly inside: one inside test decides the sign.
  if (dmin > m_impl->options.voxel_pitch) {
    return m_impl->object.is_inside(Vec3(hand_verts.row(0).transpose())) ? -dmin : dmin;
  }
  const Eigen::Matrix<bool, Eigen::Dynamic, 1> in = m_impl->object.is_inside_batch(hand_verts);
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < d.size(); ++i) best = std::min(best, in[i] ? -d[i] : double(d[i]));
  return best;
}

double SequenceSynthesizer::intersection_volume(const Points& hand_verts) const {
  // The IV metric of DESIGN §6 / paper §4.2, the same code eval uses.
  const MeshQuery hand(TriangleMesh(hand_verts, m_impl->model.faces));
  return gears::intersection_volume(m_impl->object, hand, m_impl->options.voxel_pitch);
}

SynthesizedSequence SequenceSynthesizer::synthesize(const StaticGrasp& grasp,
                                                    const std::string& obj_mesh,
                                                    uint64_t seed) const {
  const HandModel& model = m_impl->model;
  const SequenceSynthesisOptions& o = m_impl->options;
  GEARS_CHECK(grasp.pose.size() == 45, "sequence synthesis: grasp of '", grasp.object, "' has ",
              grasp.pose.size(), " pose values, expected 45");
  GEARS_CHECK(grasp.side == model.side, "sequence synthesis: grasp of '", grasp.object, "' is a ",
              grasp.side, " hand but the hand model is ", model.side,
              "; mirror one of them (data/mirror.hpp)");
  detail::DataRng rng(seed);
  const int Ta = o.approach_frames, Tc = o.carry_frames, T = Ta + Tc;
  const Vec3 J0 = rest_wrist(model, grasp.betas);

  // World placement of the object: random yaw, random xy, resting on z = 0.
  const double yaw = rng.uniform(-M_PI, M_PI);
  RigidTransform place;
  place.R = Eigen::AngleAxisd(yaw, Vec3d::UnitZ()).toRotationMatrix();
  {
    const Points v = place.rotate(m_impl->object.mesh().vertices);
    place.t = Vec3d(rng.uniform(-o.place_radius, o.place_radius),
                    rng.uniform(-o.place_radius, o.place_radius), -v.col(2).minCoeff());
  }

  // Start of the reach (paper §3.5): mean pose + noise, perturbed orientation, wrist moved back
  // along the negative palm normal by (Ta − 1) per-frame steps of reach_speed / fps.
  Eigen::VectorXf pose0 = mean_hand_pose(model);
  for (int i = 0; i < 45; ++i) {
    pose0[i] += static_cast<float>(rng.normal(o.pose_noise));
    if (model.has_joint_limits())
      pose0[i] = std::clamp(pose0[i], model.joint_limits(i, 0), model.joint_limits(i, 1));
  }
  const Vec3d eps(rng.normal(o.orient_noise), rng.normal(o.orient_noise),
                  rng.normal(o.orient_noise));
  const Vec3 orient0 =
      matrix_to_axis_angle(axis_angle_to_matrix(eps) * axis_angle_to_matrix(to_d(grasp.orient)))
          .cast<float>();
  const double reach = (Ta - 1) * o.reach_speed / o.fps;
  const Vec3 transl0 = grasp.transl - static_cast<float>(reach) * palm_normal(grasp.orient);

  SynthesizedSequence out;
  out.grasp_frame = Ta - 1;
  Sequence& s = out.sequence;
  s.fps = o.fps;
  s.side = model.side;
  s.obj_mesh = obj_mesh;
  s.hand_betas = grasp.betas;
  s.obj_transl.resize(T, 3);
  s.obj_orient.resize(T, 3);
  s.wrist_pos.resize(T, 3);
  s.wrist_orient.resize(T, 3);
  s.hand_orient.resize(T, 3);
  s.hand_pose.resize(T, 45);
  s.hand_transl.resize(T, 3);
  s.joints.resize(T, 3 * kNumJoints);

  auto store = [&](int t, const RigidTransform& obj, Vec3 orient, const Eigen::VectorXf& pose,
                   Vec3 transl, const Points& joints_tpl) {
    s.obj_transl.row(t) = obj.t.cast<float>().transpose();
    s.obj_orient.row(t) = matrix_to_axis_angle(obj.R).cast<float>().transpose();
    move_hand_rigidly(obj, J0, orient, transl);  // template frame → world
    s.hand_orient.row(t) = orient.transpose();
    s.hand_pose.row(t) = pose.transpose();
    s.hand_transl.row(t) = transl.transpose();
    const Points jw = obj.apply(joints_tpl);
    s.set_joints_at(t, jw);
    s.wrist_pos.row(t) = jw.row(0);
    s.wrist_orient.row(t) = orient.transpose();
  };

  // Reach: Eq. 15 (lerp of translation), Eq. 16 (slerp per joint), Eq. 17 (slerp of orient).
  double max_iv = 0.0, min_z = std::numeric_limits<double>::infinity();
  Points grasp_verts, grasp_joints;
  for (int t = 0; t < Ta; ++t) {
    const double u = static_cast<double>(t) / (Ta - 1);
    const double w = o.ease ? min_jerk(u) : u;
    Eigen::VectorXf pose(45);
    Vec3 orient, transl;
    if (t == Ta - 1) {  // exactly the grasp, not a round trip through quaternions
      pose = grasp.pose;
      orient = grasp.orient;
      transl = grasp.transl;
    } else {
      transl = ((1.0 - w) * to_d(transl0) + w * to_d(grasp.transl)).cast<float>();
      for (int k = 0; k < 15; ++k)
        pose.segment<3>(3 * k) = slerp_axis_angle(to_d(Vec3(pose0.segment<3>(3 * k))),
                                                  to_d(Vec3(grasp.pose.segment<3>(3 * k))), w)
                                     .cast<float>();
      orient = slerp_axis_angle(to_d(orient0), to_d(grasp.orient), w).cast<float>();
    }
    const PosedHand ph = pose_hand(model, make_hand_pose(grasp.betas, orient, pose, transl));
    // Voxels inside both meshes need a vertex within a voxel of the surface (or inside).
    const double dmin = min_distance(ph.verts);
    if (t == 0) out.start_distance = dmin;
    if (dmin < o.voxel_pitch) max_iv = std::max(max_iv, intersection_volume(ph.verts));
    min_z = std::min(min_z, static_cast<double>(place.apply(ph.verts).col(2).minCoeff()));
    store(t, place, orient, pose, transl, ph.joints);
    if (t == Ta - 1) {
      grasp_verts = ph.verts;
      grasp_joints = ph.joints;
    }
  }

  // Hold and carry: hand and object move together rigidly; object pose about its centroid,
  // world = R (v − c) + p. Lift and tilt, then put down turned about the vertical. Retried
  // with less tilt when the hand would go through the table.
  if (Tc > 0) {
    const Vec3d c = to_d(m_impl->centroid);
    const Vec3d p0 = place.apply(c);
    const Mat3d R0 = place.R;
    double tilt_scale = 1.0;
    for (int attempt = 0; attempt < 4; ++attempt, tilt_scale *= 0.5) {
      if (attempt == 3) tilt_scale = 0.0;
      const double axis_angle = rng.uniform(-M_PI, M_PI);
      const Vec3d axis(std::cos(axis_angle), std::sin(axis_angle), 0.0);
      const Mat3d R_up = Eigen::AngleAxisd(tilt_scale * rng.uniform(-o.max_tilt, o.max_tilt), axis)
                             .toRotationMatrix() *
                         R0;
      const Vec3d p_up = p0 + Vec3d(rng.uniform(-o.max_shift, o.max_shift) * 0.5,
                                    rng.uniform(-o.max_shift, o.max_shift) * 0.5,
                                    rng.uniform(o.lift_min, o.lift_max));
      const Mat3d R_end =
          Eigen::AngleAxisd(rng.uniform(-o.max_yaw, o.max_yaw), Vec3d::UnitZ()).toRotationMatrix() *
          R0;
      const Vec3d p_end = p0 + Vec3d(rng.uniform(-o.max_shift, o.max_shift),
                                     rng.uniform(-o.max_shift, o.max_shift), 0.0);
      const Eigen::Quaterniond q0(R0), q_up(R_up), q_end(R_end);
      double carry_min_z = std::numeric_limits<double>::infinity();
      std::vector<RigidTransform> poses(Tc);
      for (int j = 1; j <= Tc; ++j) {
        const double u = static_cast<double>(j) / Tc;
        Eigen::Quaterniond q;
        Vec3d p;
        if (u <= 0.5) {
          const double w = min_jerk(2.0 * u);
          q = slerp(q0, q_up, w);
          p = (1.0 - w) * p0 + w * p_up;
        } else {
          const double w = min_jerk(2.0 * u - 1.0);
          q = slerp(q_up, q_end, w);
          p = (1.0 - w) * p_up + w * p_end;
        }
        RigidTransform& pose = poses[j - 1];
        pose.R = q.normalized().toRotationMatrix();
        pose.t = p - pose.R * c;
        carry_min_z =
            std::min(carry_min_z, static_cast<double>(pose.apply(grasp_verts).col(2).minCoeff()));
      }
      if (o.table_check && carry_min_z < -o.table_tolerance && attempt < 3) continue;
      for (int j = 1; j <= Tc; ++j)
        store(Ta - 1 + j, poses[j - 1], grasp.orient, grasp.pose, grasp.transl, grasp_joints);
      min_z = std::min(min_z, carry_min_z);
      break;
    }
  }

  out.max_intersection_volume = max_iv;
  out.min_hand_z = min_z;
  if (out.start_distance < o.min_start_distance) {
    out.reject = SequenceReject::kStartInContact;
  } else if (max_iv > o.max_intersection_volume) {
    out.reject = SequenceReject::kIntersection;
  } else if (o.table_check && min_z < -o.table_tolerance) {
    out.reject = SequenceReject::kBelowTable;
  }
  return out;
}

}  // namespace gears
