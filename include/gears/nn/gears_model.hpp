/// @file
/// @brief GearsModel: JointInitNet, LocalPointNet, g_embed and JointDisplacementNet wired as in
/// paper Fig. 2, with the sensors and the IK left to the caller between its two halves.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <utility>

#include "gears/nn/config.hpp"
#include "gears/nn/joint_displacement_net.hpp"
#include "gears/nn/joint_init_net.hpp"
#include "gears/nn/local_point_net.hpp"

namespace gears {

/// What the IK and the joint-local sensor give the second half of the model (all on the
/// model's device, in the same frame as the joints it was computed from).
struct LocalSensing {
  torch::Tensor
      points;  ///< [B,T,J,K,7] xyz, normal (in T_k, Eq. 6), mask; may be undefined if r = 0
  torch::Tensor rotations;  ///< [B,T,J,3,3] global rotation of each template frame T_k (Eq. 4)
  torch::Tensor origins;    ///< [B,T,J,3] origin of each T_k; T_k⁻¹ j_k = Rᵀ(j_k − origin)
  /// The frames' JointInitNet inputs, [B,T,N,6] and [B,T,F]; needed (and set by
  /// sense_locally) only with config.displacement.frame_context.
  torch::Tensor cube, trajectory;
  /// [B,T,J,R] joint ray sensor readings (distance / range, 1 = no surface within range);
  /// needed only with config.rays.directions > 0.
  torch::Tensor rays;
};

/// Calls IK + the joint-local sensor on detached initial joints [B,T,21,3].
using LocalSensingFn = std::function<LocalSensing(const torch::Tensor& init_joints)>;

/// The two outputs of a forward pass.
struct GearsOutput {
  torch::Tensor init;     ///< [B,T,21,3] JointInitNet joints (wrist frame, joint 0 = 0)
  torch::Tensor refined;  ///< [B,T,21,3] init (detached) + displacements (Eq. 11–12)
};

/// The loss of Eq. 2 and 12 and its parts, mean squared joint errors in cm².
struct GearsLoss {
  torch::Tensor total;  ///< init_weight·init + disp_weight·disp (disp dropped without the net)
  torch::Tensor init;   ///< MSE of the initial joints over the 20 non-wrist joints
  torch::Tensor disp;   ///< MSE of the refined joints over the 20 non-wrist joints
};

/// The whole network of the paper. Built from a ModelConfig; the config is kept with it.
class GearsModelImpl : public torch::nn::Module {
 public:
  static constexpr int kJoints = 21;
  /// Network units (the sensors and joints are in metres, DESIGN §3): a fingertip's 1 cm to
  /// the surface is 0.01 next to unit normals and 6D rotations, so the first layers would see
  /// positions 10–100× weaker than directions, and Adam's fixed step size needs thousands of
  /// steps to grow those weights. Each length is divided by its natural scale at the model's
  /// boundary and the outputs multiplied back: cube points by half the cube side, local points
  /// by the sensor radius, joints and trajectory offsets by kHandScale, displacements by
  /// kDisplacementScale.
  static constexpr double kHandScale = 0.1;           ///< m, about a hand length
  static constexpr double kDisplacementScale = 0.01;  ///< m, displacements are mm to cm

  explicit GearsModelImpl(const ModelConfig& config);

  /// cube_points: [B,T,N,6]; trajectory: [B,T,F] (F = config.trajectory.feature_dim())
  /// → initial joints [B,T,21,3] in the wrist frame; joint 0 (the wrist) is zero.
  torch::Tensor init_forward(const torch::Tensor& cube_points, const torch::Tensor& trajectory);

  /// sensing: the IK frames and local points computed at init_joints [B,T,21,3]
  /// → refined joints [B,T,21,3] = init_joints.detach() + d (Eq. 7–11); the wrist stays.
  /// Without the displacement network (ablation) returns init_joints. For the iterative
  /// ablation the caller re-runs IK + sensing on the result and calls this again
  /// (config().inference.refine_iterations times in all).
  torch::Tensor refine_forward(const LocalSensing& sensing, const torch::Tensor& init_joints);

  /// Both halves with the caller's IK + sensing in between (one refinement).
  GearsOutput forward(const torch::Tensor& cube_points, const torch::Tensor& trajectory,
                      const LocalSensingFn& sense);

  /// Eq. 2 and 12 against gt [B,T,21,3] (wrist frame). `gt_init`, when defined, is the
  /// JointInitNet's own target (the ground truth on the mean hand, retarget_to_hands).
  GearsLoss loss(const GearsOutput& out, const torch::Tensor& gt,
                 const torch::Tensor& gt_init = {}) const;

  const ModelConfig& config() const { return m_config; }
  /// The first stage, e.g. to freeze it while the displacement stage trains.
  JointInitNet& joint_init() { return m_joint_init; }

 private:
  ModelConfig m_config;
  JointInitNet m_joint_init{nullptr};
  LocalPointNet m_local_net{nullptr};
  JointEmbedding m_embed{nullptr};
  JointDisplacementNet m_displacement{nullptr};
  torch::nn::Linear m_frame_context{nullptr};  ///< displacement.frame_context: context → d
  torch::nn::Sequential m_ray_net{nullptr};    ///< sensors.rays: R readings → d per joint

  /// [B,T,N,6] cube points and [B,T,F] trajectory features → the JointInitNet's inputs in
  /// network units, [B·T,N,6] and [B·T,F].
  std::pair<torch::Tensor, torch::Tensor> network_inputs(const torch::Tensor& cube_points,
                                                         const torch::Tensor& trajectory) const;
};
TORCH_MODULE(GearsModel);

/// "cpu", "cuda" or "cuda:N" → a device; throws gears::Error when CUDA is asked for but absent.
torch::Device parse_device(const std::string& name);

/// A model built from config and moved to config.device.
GearsModel make_gears_model(const ModelConfig& config);

}  // namespace gears
