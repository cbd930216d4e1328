#!/usr/bin/env python3
"""@brief Converts GRAB sequences (Taheri et al., ECCV 2020) into a gears dataset (DESIGN §4).

Python 3 + numpy only. GRAB is a licensed download; this tool reads a copy the user has.

Input: GRAB sequence files ``<grab>/s<k>/<object>_<intent>.npz`` (np.savez of pickled dicts,
loaded with allow_pickle). Used keys, as in GRAB's own code (grab/grab_preprocessing.py):
``obj_name``, ``framerate`` (120), ``rhand``/``lhand`` = {'params': {'global_orient' (T,3),
'transl' (T,3), 'fullpose' (T,45) full axis-angle; 'hand_pose' is the 24-D PCA code and is
used only when it is 45 wide}}, ``object`` = {'params': {'transl' (T,3), 'global_orient'
(T,3)}, 'object_mesh': path relative to the folder above <grab>}, ``contact`` =
{'object': (T, N) int body-part id touching each object vertex, 0 for none}.

Assumptions (stated in docs/DATA.md):
- GRAB fits MANO with flat_hand_mean=True, so 'fullpose' is the absolute local joint rotations,
  which is what our hand_pose holds.
- GRAB hands use a per-subject template mesh (vtemp) rather than shape coefficients; we pose the
  hand file given with --hand at zero shape, so joints differ from GRAB's by the subject's shape
  (millimetres). Give a converted MANO file for MANO-faithful joints.
- Contact part ids follow GRAB's tools/utils.py: left hand 21 and 26-40, right hand 22 and
  41-55.

Output: a gears dataset folder: dataset.json, objects/<name>.obj (+ .mirror.obj), one shard per
subject folder with one .npz per clip. Clips: 120 -> 30 fps by taking every 4th frame; for each
hand, the runs of frames in which the other hand does not touch the object (at least
--min-frames long, and the hand itself touching somewhere in the run); left-hand clips are
mirrored in x into right-hand clips (DESIGN §3), with the mirrored object mesh. Splits by
object as the GEARS and TOCH code: test mug, wineglass, camera, binoculars, fryingpan,
toothpaste; val apple, toothbrush, elephant, hand; the rest train.
"""

import argparse
import glob
import io
import json
import os
import shutil
import struct
import sys

import numpy as np

FORMAT_VERSION = 1
SPLITS = {
    "test": ["mug", "wineglass", "camera", "binoculars", "fryingpan", "toothpaste"],
    "val": ["apple", "toothbrush", "elephant", "hand"],
}
LEFT_HAND_PARTS = [21] + list(range(26, 41))
RIGHT_HAND_PARTS = [22] + list(range(41, 56))
TIP_JOINTS = [16, 17, 18, 19, 20]  # thumb, index, middle, ring, pinky tips (DESIGN §3)


# ----------------------------------------------------------------------------- hand model


class Hand:
    """The hand file of DESIGN §4 and MANO-convention posing (vertices = LBS + transl)."""

    def __init__(self, path=None, arrays=None):
        z = dict(np.load(path)) if path is not None else arrays
        self.v_template = np.asarray(z["v_template"], np.float64)
        self.faces = np.asarray(z["f"], np.int64)
        self.J_regressor = np.asarray(z["J_regressor"], np.float64)
        self.weights = np.asarray(z["weights"], np.float64)
        self.posedirs = np.asarray(z["posedirs"], np.float64)
        self.shapedirs = np.asarray(z["shapedirs"], np.float64)
        self.parents = np.asarray(z["kintree_table"], np.int64)[0].copy()
        self.parents[0] = -1
        self.tips = np.asarray(z["tip_vertex_ids"], np.int64)
        self.side = str(z["side"]) if "side" in z else "right"
        self.num_betas = self.shapedirs.shape[2]

    def mirrored(self):
        """The opposite hand (DESIGN §3), as HandModel::mirrored builds it."""
        m = Hand.__new__(Hand)
        m.__dict__.update(self.__dict__)
        m.v_template = self.v_template * [-1, 1, 1]
        m.shapedirs = self.shapedirs * np.array([-1, 1, 1])[None, :, None]
        # Pose feature (R - I) entries flip by m_i m_j under M R M.
        s = np.array([-1, 1, 1])
        feat = np.tile(np.outer(s, s).reshape(9), 15)
        m.posedirs = self.posedirs * s[None, :, None] * feat[None, None, :]
        m.faces = self.faces[:, [0, 2, 1]]
        m.side = "left" if self.side == "right" else "right"
        return m

    def rest_wrist(self, betas):
        v = self.v_template + self.shapedirs[:, :, : len(betas)] @ betas
        return self.J_regressor[0] @ v

    def joints(self, betas, orient, pose, transl):
        """Joints (T,21,3) of T frames: orient (T,3), pose (T,45), transl (T,3)."""
        T = orient.shape[0]
        v = self.v_template + self.shapedirs[:, :, : len(betas)] @ betas
        J = self.J_regressor @ v
        aa = np.concatenate([orient[:, None, :], pose.reshape(T, 15, 3)], axis=1)
        R = rodrigues(aa.reshape(-1, 3)).reshape(T, 16, 3, 3)
        feat = (R[:, 1:] - np.eye(3)).reshape(T, 135)
        vp = v[None] + np.einsum("vck,tk->tvc", self.posedirs, feat)
        G = np.zeros((T, 16, 3, 3))
        t = np.zeros((T, 16, 3))
        for k in range(16):
            p = self.parents[k]
            if p < 0:
                G[:, k] = R[:, k]
                t[:, k] = J[k]
            else:
                G[:, k] = G[:, p] @ R[:, k]
                t[:, k] = t[:, p] + np.einsum("tij,j->ti", G[:, p], J[k] - J[p])
        out = np.zeros((T, 21, 3))
        out[:, :16] = t + transl[:, None, :]
        # Tips are skinned vertices: A_k x = G_k (x - J_k) + t_k blended by the weights.
        for i, vid in enumerate(self.tips):
            w = self.weights[vid]
            x = vp[:, vid]
            y = np.einsum("k,tkij,tkj->ti", w, G, x[:, None, :] - J[None]) + np.einsum(
                "k,tki->ti", w, t
            )
            out[:, TIP_JOINTS[i]] = y + transl
        return out


def rodrigues(aa):
    """Axis-angle (N,3) -> rotation matrices (N,3,3)."""
    theta = np.linalg.norm(aa, axis=1)
    K = np.zeros((len(aa), 3, 3))
    small = theta < 1e-12
    axis = np.where(small[:, None], 0.0, aa / np.where(small, 1.0, theta)[:, None])
    K[:, 0, 1], K[:, 0, 2] = -axis[:, 2], axis[:, 1]
    K[:, 1, 0], K[:, 1, 2] = axis[:, 2], -axis[:, 0]
    K[:, 2, 0], K[:, 2, 1] = -axis[:, 1], axis[:, 0]
    s = np.sin(theta)[:, None, None]
    c = (1 - np.cos(theta))[:, None, None]
    return np.eye(3)[None] + s * K + c * (K @ K)


# ----------------------------------------------------------------------------- meshes


def read_mesh(path):
    """Vertices (V,3) and triangles (F,3) of a PLY (ascii or binary) or OBJ file."""
    if path.lower().endswith(".obj"):
        return read_obj(path)
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header") + len(b"end_header")
    while data[end : end + 1] in (b"\r", b"\n"):
        end += 1
        if data[end - 1 : end] == b"\n":
            break
    header = data[:end].decode("ascii", "replace").splitlines()
    fmt, elements = "ascii", []
    for line in header:
        w = line.split()
        if not w:
            continue
        if w[0] == "format":
            fmt = w[1]
        elif w[0] == "element":
            elements.append([w[1], int(w[2]), []])
        elif w[0] == "property":
            elements[-1][2].append(w[1:])
    sizes = {"char": "b", "uchar": "B", "int8": "b", "uint8": "B", "short": "h",
             "ushort": "H", "int16": "h", "uint16": "H", "int": "i", "uint": "I",
             "int32": "i", "uint32": "I", "float": "f", "float32": "f", "double": "d",
             "float64": "d"}
    body = data[end:]
    verts, faces = None, []
    if fmt == "ascii":
        tokens = body.split()
        pos = 0
        for name, count, props in elements:
            rows = []
            for _ in range(count):
                row = []
                for p in props:
                    if p[0] == "list":
                        n = int(tokens[pos]); pos += 1
                        row.append([int(x) for x in tokens[pos : pos + n]]); pos += n
                    else:
                        row.append(float(tokens[pos])); pos += 1
                rows.append(row)
            if name == "vertex":
                names = [p[-1] for p in props]
                verts = np.array([[r[names.index(c)] for c in "xyz"] for r in rows])
            elif name == "face":
                faces = [r[0] for r in rows]
    else:
        order = "<" if fmt == "binary_little_endian" else ">"
        pos = 0
        for name, count, props in elements:
            if all(p[0] != "list" for p in props):
                dt = np.dtype([(p[1], order + sizes[p[0]]) for p in props])
                arr = np.frombuffer(body, dt, count, pos)
                pos += dt.itemsize * count
                if name == "vertex":
                    verts = np.stack([arr[c].astype(np.float64) for c in "xyz"], axis=1)
                continue
            rows = []
            for _ in range(count):
                row = []
                for p in props:
                    if p[0] == "list":
                        cs, isz = sizes[p[1]], sizes[p[2]]
                        (n,) = struct.unpack_from(order + cs, body, pos)
                        pos += struct.calcsize(cs)
                        row.append(list(struct.unpack_from(order + isz * n, body, pos)))
                        pos += struct.calcsize(isz) * n
                    else:
                        (x,) = struct.unpack_from(order + sizes[p[0]], body, pos)
                        pos += struct.calcsize(sizes[p[0]])
                        row.append(x)
                rows.append(row)
            if name == "face":
                faces = [r[0] for r in rows]
    if verts is None:
        raise SystemExit("error: %s: no vertex element" % path)
    return verts, triangulate(faces)


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "v":
                verts.append([float(x) for x in w[1:4]])
            elif w[0] == "f":
                faces.append([int(x.split("/")[0]) - 1 for x in w[1:]])
    return np.array(verts), triangulate(faces)


def triangulate(polys):
    tris = [[p[0], p[i], p[i + 1]] for p in polys for i in range(1, len(p) - 1)]
    return np.array(tris, np.int64).reshape(-1, 3)


def write_obj(path, verts, faces):
    """Wavefront OBJ with float32-exact coordinates (%.9g), written atomically. (OBJ rather
    than binary PLY: assimp 5's binary PLY reader skips a leading newline byte of the vertex
    data, which misreads meshes whose first coordinate happens to start with 0x0a.)"""
    lines = ["v %.9g %.9g %.9g" % tuple(v) for v in np.asarray(verts, np.float32).tolist()]
    lines += ["f %d %d %d" % tuple(f) for f in (np.asarray(faces) + 1).tolist()]
    atomic_write(path, ("\n".join(lines) + "\n").encode())


# ----------------------------------------------------------------------------- output


def atomic_write(path, data):
    tmp = "%s.tmp-%d" % (path, os.getpid())
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def save_json(path, obj):
    atomic_write(path, (json.dumps(obj, indent=2, sort_keys=True) + "\n").encode())


def save_sequence(path, arrays):
    b = io.BytesIO()
    np.savez_compressed(b, **arrays)
    atomic_write(path, b.getvalue())


def mirror_aa(a):
    return a * np.array([1, -1, -1], a.dtype)


def mirror_pts(p):
    return p * np.array([-1, 1, 1], p.dtype)


def split_of(name):
    for s, names in SPLITS.items():
        if name in names:
            return s
    return "train"


def runs(mask, min_len):
    """[start, end) of the runs of True in mask at least min_len long."""
    out, start = [], None
    for i, m in enumerate(list(mask) + [False]):
        if m and start is None:
            start = i
        elif not m and start is not None:
            if i - start >= min_len:
                out.append((start, i))
            start = None
    return out


def load_grab(path):
    z = np.load(path, allow_pickle=True)
    return {k: (z[k].item() if z[k].dtype == object and z[k].shape == () else z[k]) for k in z.files}


RATES_TOLD = set()  # the sequence frame rates whose clip rate differs from --fps, said once each


class BadSequence(Exception):
    """A GRAB sequence file that does not hold what the importer reads; the message says what."""


def field(g, path):
    """g["a"]["b"]... for path "a.b...", or BadSequence naming the missing key."""
    cur = g
    for i, key in enumerate(path.split(".")):
        if not isinstance(cur, dict) or key not in cur:
            raise BadSequence("no key '%s'" % ".".join(path.split(".")[: i + 1]))
        cur = cur[key]
    return cur


def as_frames(value, name, T, width):
    """`value` as a (T, width) float array, or BadSequence saying how its shape differs."""
    a = np.asarray(value, np.float64)
    if a.ndim == 0 or a.shape[0] != T or a.size != T * width:
        raise BadSequence("'%s' has shape %s; expected (%d, %d), one row per frame of the object"
                          % (name, a.shape, T, width))
    return a.reshape(T, width)


def frames_of(g, path, T, width):
    """The (T, width) float array at `path` of the sequence."""
    return as_frames(field(g, path), path, T, width)


def hand_params(g, key, T):
    p = field(g, key + ".params")
    name = key + ".params.fullpose"
    pose = p.get("fullpose")
    if pose is None or np.asarray(pose).shape[-1] != 45:
        if "hand_pose" in p and np.asarray(p["hand_pose"]).shape[-1] == 45:
            name, pose = key + ".params.hand_pose", p["hand_pose"]
        else:
            widths = {k: np.asarray(p[k]).shape[-1] for k in ("fullpose", "hand_pose") if k in p}
            raise BadSequence("'%s.params' has no 45-D pose (%s); a PCA pose must be converted "
                              "with MANO's components first"
                              % (key, ", ".join("%s is %d-D" % kv for kv in widths.items())
                                 or "neither 'fullpose' nor 'hand_pose'"))
    return (frames_of(g, key + ".params.global_orient", T, 3),
            as_frames(pose, name, T, 45),
            frames_of(g, key + ".params.transl", T, 3))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grab", required=True,
                    help="GRAB folder (holding s1 ... s10) or one sequence .npz")
    ap.add_argument("-o", "--output", required=True, help="dataset folder to create")
    ap.add_argument("--hand", required=True, help="right hand file (DESIGN §4 npz)")
    ap.add_argument("--left-hand", help="left hand file (default: the right one mirrored)")
    ap.add_argument("--mesh-root", help="folder GRAB's object_mesh paths are relative to "
                    "(default: the folder above --grab)")
    ap.add_argument("--fps", type=float, default=30.0, help="output frame rate")
    ap.add_argument("--min-frames", type=int, default=30, help="shortest clip kept (frames)")
    ap.add_argument("--keep-no-contact", action="store_true",
                    help="keep clips in which the hand never touches the object")
    a = ap.parse_args(argv)

    # Everything that can be checked before any output is written.
    if not os.path.exists(a.grab):
        raise SystemExit("error: --grab %s does not exist" % a.grab)
    if a.fps <= 0:
        raise SystemExit("error: --fps must be positive, got %g" % a.fps)
    if a.min_frames < 1:
        raise SystemExit("error: --min-frames must be at least 1, got %d" % a.min_frames)
    if os.path.exists(a.output) and not os.path.isdir(a.output):
        raise SystemExit("error: -o %s is a file; give a folder to create" % a.output)

    def load_hand(path, option):
        if not os.path.isfile(path):
            raise SystemExit("error: %s %s is not a file" % (option, path))
        try:
            return Hand(path)
        except (KeyError, ValueError, OSError, IndexError) as e:
            raise SystemExit("error: %s %s is not a hand file (DESIGN §4; %s)" % (option, path, e))

    right = load_hand(a.hand, "--hand")
    if right.side != "right":
        raise SystemExit("error: --hand must be a right hand, got %s" % right.side)
    left = load_hand(a.left_hand, "--left-hand") if a.left_hand else right.mirrored()
    if left.side != "left":
        raise SystemExit("error: --left-hand must be a left hand, got %s" % left.side)
    if os.path.isdir(a.grab):
        files = sorted(glob.glob(os.path.join(a.grab, "*", "*.npz")))
        grab_dir = a.grab
    else:
        files = [a.grab]
        grab_dir = os.path.dirname(os.path.dirname(os.path.abspath(a.grab)))
    if not files:
        raise SystemExit("error: no GRAB sequences (<grab>/s*/<name>.npz) in %s" % a.grab)
    mesh_root = a.mesh_root or os.path.dirname(os.path.abspath(grab_dir))
    if os.path.exists(os.path.join(a.output, "dataset.json")):
        raise SystemExit("error: %s already holds a dataset; choose a new folder" % a.output)
    for d in ("objects", "shards", "hand"):
        os.makedirs(os.path.join(a.output, d), exist_ok=True)

    shutil.copyfile(a.hand, os.path.join(a.output, "hand", "right.npz"))
    betas = np.zeros(right.num_betas)
    J0r, J0l = right.rest_wrist(betas), left.rest_wrist(betas)
    objects, shards = {}, {}
    for f in files:
        subject = os.path.basename(os.path.dirname(os.path.abspath(f)))
        shards.setdefault(subject, []).append(f)

    shard_list = []
    for k, subject in enumerate(sorted(shards)):
        name = "%05d" % k
        sdir = os.path.join(a.output, "shards", name)
        os.makedirs(sdir, exist_ok=True)
        entries = []
        for f in shards[subject]:
            try:
                entries += import_sequence(f, a, name, subject, objects, mesh_root, right, left,
                                           betas, J0r, J0l)
            except BadSequence as e:
                raise SystemExit("error: %s: %s; %s is incomplete (no dataset.json yet): fix or "
                                 "leave out the file and run again" % (f, e, a.output))
        save_json(os.path.join(sdir, "index.json"),
                  {"format_version": FORMAT_VERSION, "shard": k, "sequences": entries})
        shard_list.append({"name": name, "objects": sorted({e["object"] for e in entries})})
    finish(a, objects, shard_list, len(files))
    return 0


def import_sequence(f, a, name, subject, objects, mesh_root, right, left, betas, J0r, J0l):
    """The clips of one GRAB sequence file, written into shard `name`; their index entries."""
    entries = []
    try:
        g = load_grab(f)
    except Exception as e:  # not an npz, or one numpy cannot unpickle
        raise BadSequence("not a GRAB sequence (%s)" % e)
    obj = str(field(g, "obj_name"))
    rate = float(field(g, "framerate"))
    step = max(1, int(round(rate / a.fps)))
    if abs(rate / step - a.fps) > 1e-6 and rate not in RATES_TOLD:
        RATES_TOLD.add(rate)
        print("grab_to_gears: %g fps sequences give clips of %g fps for --fps %g (every "
              "%d frames)" % (rate, rate / step, a.fps, step), file=sys.stderr)
    T = np.asarray(field(g, "object.params.transl")).shape[0]
    idx = np.arange(0, T, step)
    if obj not in objects:
        mesh_file = os.path.join(mesh_root, str(field(g, "object.object_mesh")))
        if not os.path.isfile(mesh_file):
            raise BadSequence("its object mesh %s does not exist; give the folder GRAB's "
                              "object_mesh paths are relative to (--mesh-root)" % mesh_file)
        v, fc = read_mesh(mesh_file)
        write_obj(os.path.join(a.output, "objects", obj + ".obj"), v, fc)
        write_obj(os.path.join(a.output, "objects", obj + ".mirror.obj"),
                  mirror_pts(v), fc[:, [0, 2, 1]])
        objects[obj] = {"name": obj, "split": split_of(obj),
                        "mesh": "objects/%s.obj" % obj,
                        "mesh_mirrored": "objects/%s.mirror.obj" % obj,
                        "source": str(g["object"]["object_mesh"])}
    contact = np.asarray(field(g, "contact.object"))
    if contact.ndim != 2 or contact.shape[0] != T:
        raise BadSequence("'contact.object' has shape %s; expected one row of contact labels "
                          "per frame of the object (%d)" % (contact.shape, T))
    contact = contact[idx]
    touch = {"right": np.isin(contact, RIGHT_HAND_PARTS).any(axis=1),
             "left": np.isin(contact, LEFT_HAND_PARTS).any(axis=1)}
    o_t = frames_of(g, "object.params.transl", T, 3)[idx]
    o_r = frames_of(g, "object.params.global_orient", T, 3)[idx]
    stem = os.path.splitext(os.path.basename(f))[0]
    for side, other, key in (("right", "left", "rhand"), ("left", "right", "lhand")):
        orient, pose, transl = (x[idx] for x in hand_params(g, key, T))
        for (s, e) in runs(~touch[other], a.min_frames):
            if not a.keep_no_contact and not touch[side][s:e].any():
                continue
            h_o, h_p, h_t = orient[s:e], pose[s:e], transl[s:e]
            ot, orr = o_t[s:e], o_r[s:e]
            mesh = "../../objects/%s.obj" % obj
            if side == "left":
                joints = mirror_pts(left.joints(betas, h_o, h_p, h_t))
                # transl' = M (J0_left + transl) - J0_right: the pivots differ.
                h_t = mirror_pts(J0l + h_t) - J0r
                h_o, h_p = mirror_aa(h_o), mirror_aa(h_p.reshape(-1, 3)).reshape(-1, 45)
                ot, orr = mirror_pts(ot), mirror_aa(orr)
                mesh = "../../objects/%s.mirror.obj" % obj
            else:
                joints = right.joints(betas, h_o, h_p, h_t)
            file = "shards/%s/%s_%s_%s_%04d.npz" % (name, subject, stem, side, s)
            f32 = lambda x: np.ascontiguousarray(x, np.float32)
            save_sequence(os.path.join(a.output, file), {
                "fps": np.array(rate / step), "side": np.array("right"),
                "obj_mesh": np.array(mesh), "obj_transl": f32(ot), "obj_orient": f32(orr),
                "wrist_pos": f32(joints[:, 0]), "wrist_orient": f32(h_o),
                "hand_betas": f32(betas), "hand_orient": f32(h_o),
                "hand_pose": f32(h_p), "hand_transl": f32(h_t), "joints": f32(joints)})
            entries.append({"file": file, "object": obj, "split": split_of(obj),
                            "side": "right", "frames": int(e - s),
                            "source": "%s/%s" % (subject, os.path.basename(f)),
                            "source_hand": side, "source_frames": [int(idx[s]), int(idx[e - 1])]})
    return entries


def finish(a, objects, shard_list, num_files):
    """dataset.json, written last: a folder without it is an import that did not finish."""
    splits = {s: sorted(n for n, o in objects.items() if o["split"] == s)
              for s in ("train", "val", "test")}
    save_json(os.path.join(a.output, "dataset.json"), {
        "format": "gears-dataset", "format_version": FORMAT_VERSION, "complete": True,
        "generator": {"tool": "tools/grab_to_gears.py", "seed": 0,
                      "settings": {"fps": a.fps, "min_frames": a.min_frames,
                                   "hand": os.path.basename(a.hand),
                                   "left_hand": os.path.basename(a.left_hand or ""),
                                   "keep_no_contact": a.keep_no_contact}},
        "hand": {"right": "hand/right.npz", "left": ""},
        "objects": [objects[n] for n in sorted(objects)], "splits": splits,
        "shards": shard_list})
    n = sum(len(json.load(open(os.path.join(a.output, "shards", s["name"], "index.json")))["sequences"])
            for s in shard_list)
    print("grab_to_gears: %d files -> %d clips of %d objects in %s" % (num_files, n, len(objects),
                                                                       a.output))


if __name__ == "__main__":
    sys.exit(main())
