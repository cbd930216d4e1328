/// @file
/// @brief Small glTF test scenes shared by the export and task tests: a box and a three-joint rig.
#pragma once

#include <algorithm>

#include "gears/io/gltf_export.hpp"

namespace gears::test {

/// A unit-ish box centred at the origin (8 vertices, 12 outward triangles).
inline void make_box(Points& v, Faces& f) {
  v.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    v.row(i) << ((i & 1) ? 0.05f : -0.05f), ((i & 2) ? 0.03f : -0.03f), ((i & 4) ? 0.02f : -0.02f);
  f.resize(12, 3);
  f << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1,
      3, 5, 3, 7, 5;
}

/// A rig of three joints in a chain along x (a finger: root near the origin, then 3 and 6 cm
/// out) skinning a bar of vertices, bending and moving over the frames. Vertex i lies at
/// x = 0.01 i with weights shared between two joints.
inline SkinnedHandTrack make_rig(int frames = 12) {
  SkinnedHandTrack r;
  r.name = "rig";
  const int V = 9;
  r.rest_vertices.resize(V, 3);
  for (int i = 0; i < V; ++i) r.rest_vertices.row(i) << 0.01f * i, 0.004f * (i % 2), 0.002f;
  r.faces.resize(V - 2, 3);
  for (int i = 0; i + 2 < V; ++i) r.faces.row(i) << i, i + 1, i + 2;
  r.rest_joints.resize(3, 3);
  r.rest_joints << 0.001f, 0.003f, 0.002f, 0.03f, 0.001f, 0.004f, 0.06f, 0.002f, 0.0f;
  r.parents = {-1, 0, 1};
  r.joint_ids.resize(V, 4);
  r.joint_weights.resize(V, 4);
  for (int i = 0; i < V; ++i) {
    const int a = std::min(i / 3, 2), b = (a + 1) % 3;
    const float w = 0.5f + 0.05f * static_cast<float>(i % 3);
    r.joint_ids.row(i) << a, b, 0, 0;  // unused influences name joint 0
    r.joint_weights.row(i) << w, 1.0f - w, 0.0f, 0.0f;
  }
  r.rotations.resize(frames, 9);
  r.translation.resize(frames, 3);
  for (int k = 0; k < frames; ++k) {
    const float a = 0.1f * static_cast<float>(k);
    r.rotations.row(k) << 0.2f * a, 0.0f, a, 0.0f, 0.0f, 1.5f * a, 0.3f * a, 0.0f, 2.0f * a;
    r.translation.row(k) << 0.01f * static_cast<float>(k), 0.02f, 0.1f;
  }
  return r;
}

/// The box of make_box as an object that turns by `turn` (axis-angle, rad) and moves by `step`
/// (m) per frame from 10 cm up, over `frames` frames.
inline RigidMeshTrack moving_box(int frames, const Vec3d& turn, const Vec3d& step) {
  RigidMeshTrack obj;
  obj.name = "box";
  make_box(obj.vertices, obj.faces);
  for (int k = 0; k < frames; ++k)
    obj.poses.push_back(RigidTransform::from_axis_angle(k * turn, Vec3d(0, 0, 0.1) + k * step));
  return obj;
}

}  // namespace gears::test
