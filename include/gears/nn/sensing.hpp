/// @file
/// @brief The bridge from the sensors to the network tensors: per-window inputs that do not
/// depend on the network (cube sensor, trajectory, ground truth), and the joint-local sensing
/// that runs between the network's two halves (IK → T_k → local points, paper §3.2).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "gears/core/trajectory.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/nn/gears_model.hpp"
#include "gears/sensors/object_surface.hpp"

namespace gears {

/// The surfaces one object needs: dense samples for the cube crop, fewer for the ball query,
/// and with the joint ray sensor the mesh's ray-casting BVH.
struct ObjectSurfaces {
  std::shared_ptr<const ObjectSurface> cube;
  std::shared_ptr<const ObjectSurface> local;
  std::shared_ptr<const MeshQuery> mesh;  ///< only with config.rays.directions > 0
};

/// Samples both surfaces of a mesh with the configured counts (seeded); builds the mesh query
/// when the configuration uses the joint ray sensor.
ObjectSurfaces make_object_surfaces(const TriangleMesh& mesh, const ModelConfig& config,
                                    uint64_t seed);

/// Inputs of T consecutive frames of one sequence, in the wrist frame of each frame.
struct WindowInputs {
  torch::Tensor cube;                           ///< [T,N,6] cube sensor points (Eq. 1)
  torch::Tensor trajectory;                     ///< [T,F] trajectory features
  torch::Tensor cube_empty;                     ///< [T] bool: the crop was empty (inputs are zeros)
  std::vector<RigidTransform> object_in_wrist;  ///< T object poses in each frame's wrist frame
  std::vector<RigidTransform> wrist;            ///< T wrist poses (world), to go back to world
  ObjectSurfaces surfaces;
  /// The hand's rest skeleton (21 by 3) when its shape is known (Sequence::hand_betas); empty:
  /// the model's mean hand. The IK aligns to it and retarget_to_hands moves poses onto it.
  Points rest;
};

/// Reads the cube sensor and the trajectory features for frames [start, start + T) (clamped
/// to the sequence: frames past the end repeat the last one, so any length can be windowed).
/// Seeds of the cube draws derive from `seed` and the frame index.
WindowInputs prepare_window(const Trajectory& wrist, const Trajectory& object,
                            const ObjectSurfaces& surfaces, int start, int T,
                            const ModelConfig& config, uint64_t seed);

/// Joints [T,21,3] in each frame's wrist frame from world joints (#T by 63).
torch::Tensor joints_to_wrist_frame(const MatrixXfR& world_joints,
                                    const std::vector<RigidTransform>& wrist);
/// World joints (#T by 63) from joints [T,21,3] in each frame's wrist frame.
MatrixXfR joints_to_world(const torch::Tensor& wrist_joints,
                          const std::vector<RigidTransform>& wrist);

/// Stacks windows' cube and trajectory tensors into [B,T,...] batches.
torch::Tensor stack_cube(const std::vector<const WindowInputs*>& windows);
torch::Tensor stack_trajectory(const std::vector<const WindowInputs*>& windows);

/// The JointInitNet predicts joints of the mean hand (the rest skeleton [21,3]); a window
/// whose hand shape is known (WindowInputs::rest) gets them moved onto that hand's skeleton
/// (retarget_joints), so its knuckles and bone lengths are the hand's own. joints [B,T,21,3],
/// wrist frame; windows without a shape keep theirs; a degenerate frame stays as it is.
torch::Tensor retarget_to_hands(const torch::Tensor& joints,
                                const std::vector<const WindowInputs*>& windows,
                                const torch::Tensor& rest_skeleton);

/// IK of the (detached) joints [B,T,21,3] against the rest skeleton [21,3] (a window's own
/// WindowInputs::rest when it has one) gives each joint's
/// template frame T_k (Eq. 3–4); the joint-local sensor reads the window's object around
/// each joint in T_k (Eq. 5–6). Origins are the wrist (zero), so the joint embedding sees
/// R_kᵀ j_k (Eq. 7). With config.rays.directions > 0 the joint ray sensor reads the object
/// along the same frames (LocalSensing::rays).
LocalSensing sense_locally(const torch::Tensor& joints,
                           const std::vector<const WindowInputs*>& windows,
                           const torch::Tensor& rest_skeleton, const ModelConfig& config);

}  // namespace gears
