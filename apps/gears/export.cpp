/// @file
/// @brief `gears export SEQUENCE.npz -o OUT.glb [--hand FILE] [--compare OTHER.npz]`: an
/// animated binary glTF of a clip (object on its trajectory, hand per frame, joint markers,
/// per-frame penetration depth and contact) for the web viewer, Blender or any glTF tool.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <tuple>

#include "commands.hpp"
#include "export_glb.hpp"
#include "gears/core/error.hpp"
#include "gears/core/format.hpp"
#include "gears/core/log.hpp"
#include "gears/core/progress.hpp"
#include "gears/geometry/mesh_query.hpp"
#include "gears/geometry/point_index.hpp"
#include "gears/geometry/triangle_mesh.hpp"
#include "gears/hand/default_hand.hpp"
#include "gears/hand/hand_bvh.hpp"
#include "gears/hand/hand_model.hpp"
#include "gears/hand/hand_rig.hpp"
#include "gears/hand/pose_hand.hpp"
#include "gears/io/atomic_file.hpp"
#include "gears/io/gltf_export.hpp"
#include "gears/io/mesh_io.hpp"
#include "gears/io/sequence_io.hpp"

namespace fs = std::filesystem;

namespace gears::cli {

namespace {

/// Contact distance of DESIGN §6: an object vertex is in contact when a hand vertex lies
/// within 2 mm; the heat map fades out to kContactFade.
constexpr float kContactDistance = 0.002f;
constexpr float kContactFade = 0.006f;

/// Hand vertices per frame, #T by 3V: the sequence's `verts`, or the hand posed from its
/// hand_* keys. Empty when the sequence has neither.
MatrixXfR hand_vertices(const Sequence& seq, const HandModel& model, const std::string& where) {
  if (seq.verts.rows() > 0) {
    GEARS_CHECK(seq.verts.cols() == 3 * model.num_verts(), where, ": key 'verts' has ",
                seq.verts.cols() / 3, " vertices per frame but the hand model has ",
                model.num_verts(), "; pass --hand with the model that made these vertices");
    return seq.verts;
  }
  if (!seq.has_hand_pose()) return {};
  return pose_hand_motion(model, seq.hand_betas, seq.hand_orient, seq.hand_pose, seq.hand_transl)
      .verts;
}

std::vector<RigidTransform> object_poses(const Sequence& seq) {
  std::vector<RigidTransform> poses;
  for (int t = 0; t < seq.num_frames(); ++t)
    poses.push_back(
        RigidTransform::from_axis_angle(seq.obj_orient.row(t).transpose().cast<double>(),
                                        seq.obj_transl.row(t).transpose().cast<double>()));
  return poses;
}

/// Per frame: the penetration depth (mm, DESIGN §6: deepest hand vertex inside the object)
/// and the contact heat on the object's template vertices.
void contact_figures(const RigidMeshTrack& obj, const MatrixXfR& hand, std::vector<double>& pd_mm,
                     VertexContactTrack& contact) {
  const int T = static_cast<int>(hand.rows());
  const Eigen::Index V = hand.cols() / 3;
  const MeshQuery query(TriangleMesh(obj.vertices, obj.faces));
  ProgressBar bar(T, "contact", "frames");
  for (int t = 0; t < T; ++t) {
    // Into the object frame: the template mesh stays fixed, the hand moves.
    const Points world = Eigen::Map<const Points>(hand.row(t).data(), V, 3);
    const Points local = obj.poses[static_cast<size_t>(t)].inverse().apply(world);
    const Eigen::VectorXf sd = query.signed_distance_batch(local);
    pd_mm.push_back(std::max(0.0f, -sd.minCoeff()) * 1000.0);
    const PointIndex index(local);
    // The nearest hand vertex within the fade distance of each object vertex (a ball query:
    // a nearest-point search would visit most of the tree for the vertices far from the hand).
    const NeighbourTable nn = index.radius_query_batch(obj.vertices, kContactFade, 1);
    std::vector<int32_t> ids;
    std::vector<float> values;
    for (Eigen::Index i = 0; i < obj.vertices.rows(); ++i) {
      if (nn.counts[i] == 0) continue;
      const float d = std::sqrt(nn.sq_distances(i, 0));
      if (d >= kContactFade) continue;
      ids.push_back(static_cast<int32_t>(i));
      values.push_back(d <= kContactDistance
                           ? 1.0f
                           : 0.5f * (kContactFade - d) / (kContactFade - kContactDistance));
    }
    contact.indices.push_back(std::move(ids));
    contact.values.push_back(std::move(values));
    bar.tick();
  }
  bar.finish();
}

}  // namespace

void export_sequence_glb(const Sequence& seq, const std::string& seq_path, const std::string& out,
                         const GlbExportOptions& options) {
  const int T = seq.num_frames();
  AnimatedScene scene;
  scene.fps = seq.fps;

  RigidMeshTrack obj;
  obj.name = "object";
  if (options.object_mesh) {
    obj.vertices = options.object_mesh->vertices;
    obj.faces = options.object_mesh->faces;
  } else {
    MeshData mesh = read_sequence_mesh(seq_path, seq);
    obj.vertices = std::move(mesh.vertices);
    obj.faces = std::move(mesh.faces);
  }
  if (!seq.has_embedded_mesh()) obj.name = object_name_of_mesh(resolve_obj_mesh(seq_path, seq));
  obj.poses = object_poses(seq);

  const HandModel model = load_hand_or_default(options.hand_path, seq.side);
  struct Input {
    std::string path;
    const Sequence* seq;
    Rgba color;
    Rgba joint_color;
  };
  Sequence other;
  std::vector<Input> inputs = {
      {seq_path, &seq, Rgba(0.93f, 0.72f, 0.60f, 1.0f), Rgba(0.15f, 0.35f, 0.95f, 1.0f)}};
  if (!options.compare_path.empty()) {
    other = read_sequence(options.compare_path);
    GEARS_CHECK(other.num_frames() == T, options.compare_path, " has ", other.num_frames(),
                " frames but ", seq_path, " has ", T, "; --compare needs the same clip");
    // The hands are shown beside this clip's object: warn when the other clip's inputs differ.
    for (const auto& [key, a, b] : {std::tuple{"obj_transl", &seq.obj_transl, &other.obj_transl},
                                    std::tuple{"wrist_pos", &seq.wrist_pos, &other.wrist_pos}}) {
      Eigen::Index frame = 0;
      const double d = (*a - *b).rowwise().norm().maxCoeff(&frame);
      if (d > 1e-3)
        log_warn("export: " + options.compare_path + "'s " + key + " is " + fixed(d * 1e3, 1) +
                 " mm from " + seq_path + "'s at frame " + std::to_string(frame) +
                 "; --compare is meant for another hand of the same clip, and both hands are "
                 "shown with " +
                 seq_path + "'s object");
    }
    inputs.push_back({options.compare_path, &other, Rgba(0.35f, 0.72f, 0.48f, 0.85f),
                      Rgba(0.9f, 0.25f, 0.2f, 1.0f)});
  }

  std::vector<double> pd;  // the figures, of the first hand exported
  const std::string first_name = fs::path(inputs[0].path).stem().string();
  for (const auto& in : inputs) {
    std::string name = fs::path(in.path).stem().string();
    if (&in != &inputs[0] && name == first_name) name += " (compare)";
    const HandModel m = in.seq->side == model.side ? model : model.mirrored();
    MatrixXfR verts = hand_vertices(*in.seq, m, in.path);
    if (options.figures && pd.empty() && verts.rows() > 0) {
      contact_figures(obj, verts, pd, obj.contact);
      const auto max_pd = *std::max_element(pd.begin(), pd.end());
      log_info("export: penetration depth max " + fixed(max_pd, 2) + " mm");
    }
    if (verts.rows() == 0) {
      log_warn(in.path + ": no 'verts' and no hand_* keys; exporting without this hand");
    } else if (options.rig && in.seq->has_hand_pose()) {
      SkinnedHandTrack rig = hand_rig(m, *in.seq, name);
      rig.color = in.color;
      std::ostringstream note;
      note << "export: " << name << " as a rig of " << rig.rest_joints.rows() << " joints, within "
           << fixed(rig_deviation(rig, verts) * 1e3, 2)
           << " mm of the hand model's vertices (four joints per vertex"
           << (m.posedirs.cwiseAbs().maxCoeff() > 0 ? ", no pose blend shapes)" : ")");
      log_info(note.str());
      scene.rigs.push_back(std::move(rig));
    } else {
      if (options.rig)
        log_warn(in.path + ": no hand_* keys, only 'verts'; this hand is exported per vertex, " +
                 "not as a rig");
      DeformingMeshTrack hand;
      hand.name = name;
      hand.faces = m.faces;
      hand.vertices = std::move(verts);
      hand.color = in.color;
      scene.hands.push_back(std::move(hand));
    }
    if (options.joints && in.seq->has_joints()) {
      PointTrack mk;
      mk.name = name + " joints";
      mk.points = in.seq->joints;
      mk.color = in.joint_color;
      scene.markers.push_back(std::move(mk));
    }
  }

  if (!pd.empty()) scene.figures["penetration depth (mm)"] = pd;
  scene.objects.push_back(std::move(obj));

  GltfExportOptions opt;
  opt.linear_hands = !options.step;
  write_glb(scene, out, opt);
  std::cout << "export: wrote " << out << " (" << T << " frames at " << seq.fps << " fps, "
            << scene.hands.size() + scene.rigs.size() << " hand(s), " << fs::file_size(out) / 1024
            << " KiB); view it with: gears view " << out << std::endl;
}

namespace {

/// `gears export SEQ.npz -o OUT.bvh`: the hand alone, as BVH motion capture.
void export_bvh(const std::string& seq_path, const std::string& out, const std::string& hand) {
  const Sequence seq = read_sequence(seq_path);
  GEARS_CHECK(seq.has_hand_pose(), seq_path, ": no hand_orient/hand_pose/hand_transl keys; a ",
              ".bvh needs the hand's parameters (export .glb for a sequence of vertices)");
  const std::string text = hand_bvh(load_hand_or_default(hand, seq.side), seq);
  write_file_atomic(out, text.data(), text.size());
  std::cout << "export: wrote " << out << " (" << seq.num_frames() << " frames at " << seq.fps
            << " fps, 16 joints and 5 fingertips, y up, cm)" << std::endl;
}

void add_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export", "Write an animated binary glTF (.glb) of a sequence for the viewer or Blender");
  static std::string seq_path, out, unit;
  static GlbExportOptions o;
  static bool no_joints = false, no_figures = false;
  cmd->add_option("SEQUENCE", seq_path, "sequence .npz (DESIGN §4)")->required();
  cmd->add_option("-o,--output", out,
                  ".glb to write (the object, the hand, joints and figures), or .bvh (the hand's "
                  "skeleton and its rotations per frame: y up, centimetres, Z X Y Euler angles)")
      ->required()
      ->check(output_file({".glb", ".bvh"}));
  cmd->add_option("--hand", o.hand_path,
                  "hand model .npz (default: the open hand of the sequence's side)");
  cmd->add_option("--compare", o.compare_path,
                  "a second sequence of the same clip (ground truth or a baseline), drawn as a "
                  "second hand in another colour");
  cmd->add_option("--unit", unit,
                  "length unit of the sequence's obj_mesh file: m, cm or mm (default: its "
                  "obj_mesh_unit, else m)")
      ->check(CLI::IsMember({"m", "cm", "mm"}));
  cmd->add_flag("--no-joints", no_joints, "leave out the joint markers");
  cmd->add_flag("--no-figures", no_figures,
                "leave out penetration depth and contact (computed per frame otherwise)");
  cmd->add_flag("--step", o.step, "no blending between frames (STEP interpolation)");
  cmd->add_flag("--rig", o.rig,
                "each hand as a skinned rig (16 joints, their rotations per frame, four joints "
                "per vertex) rather than every vertex of every frame: what Blender, Maya or a "
                "game engine animate and edit; the hand model's pose blend shapes are left out");
  cmd->callback([] {
    if (std::filesystem::path(out).extension() == ".bvh") {
      GEARS_CHECK(o.compare_path.empty(), "export: --compare needs a .glb; a .bvh holds one hand ",
                  "(export the other sequence to a .bvh of its own)");
      export_bvh(seq_path, out, o.hand_path);
      return;
    }
    o.joints = !no_joints;
    o.figures = !no_figures;
    Sequence seq = read_sequence(seq_path);
    if (!unit.empty()) seq.obj_mesh_unit = unit;
    export_sequence_glb(seq, seq_path, out, o);
  });
}

}  // namespace

GEARS_REGISTER_COMMAND("", "export", add_export_command);

}  // namespace gears::cli
