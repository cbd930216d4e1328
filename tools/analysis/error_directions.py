#!/usr/bin/env python3
"""@brief Which way the joint errors point: along the object's surface normal or across it.

Python 3 + numpy; calls the `gears` CLI (`synthesize --no-fit`: the networks' raw joints). For
every joint near the object in the ground truth, the error vector of JointInitNet alone
(`joints_init`) and of gears (`joints`) is split into its component along the surface normal
at the ground-truth joint's closest surface point (how far off the surface the joint sits) and
the rest (where on the surface it sits). A joint-local sensor sees the first; the second needs
the grasp as a whole. A second table splits each fingertip's error in its finger's frame (the
ground truth's plane through knuckle, middle joint and tip): sideways out of that plane (the
finger's spread), along knuckle → tip (its reach) and along the sweep of its flexion.

    /usr/bin/python3 tools/analysis/error_directions.py runs/default/data --clips 144

Right-hand clips only (the left ones are their mirror images).
"""
import argparse
import hashlib
import json
import os
import subprocess
import tempfile

import numpy as np

from hand_pose_cli import DEFAULT_GEARS


def rotation(aa):
    """Rodrigues: axis-angle rows (N by 3) to rotation matrices (N by 3 by 3)."""
    th = np.linalg.norm(aa, axis=-1)[:, None, None]
    k = aa / np.maximum(th[:, :, 0], 1e-12)
    K = np.zeros((len(aa), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K -= K.transpose(0, 2, 1)
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def load_obj(path):
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith('v '):
                v.append([float(x) for x in line.split()[1:4]])
            elif line.startswith('f '):
                f.append([int(x.split('/')[0]) - 1 for x in line.split()[1:4]])
    return np.array(v), np.array(f)


def surface_samples(v, f, n, rng):
    """Area-weighted points on the mesh with their faces' normals."""
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    cross = np.cross(b - a, c - a)
    area = np.linalg.norm(cross, axis=1)
    face = rng.choice(len(f), n, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(n))[:, None], rng.random(n)[:, None]
    p = (1 - r1) * a[face] + r1 * (1 - r2) * b[face] + r1 * r2 * c[face]
    return p, cross[face] / np.maximum(area[face, None], 1e-18)


def nearest(points, samples, chunk=512):
    """Index of and distance to each point's nearest sample (|p|² + |s|² − 2 p·s, by rows)."""
    idx, dist = np.empty(len(points), int), np.empty(len(points))
    s2 = (samples ** 2).sum(1)
    for s in range(0, len(points), chunk):
        p = points[s:s + chunk]
        d2 = (p ** 2).sum(1)[:, None] + s2[None] - 2 * p @ samples.T
        idx[s:s + chunk] = d2.argmin(1)
        dist[s:s + chunk] = np.sqrt(np.maximum(d2[np.arange(len(p)), idx[s:s + chunk]], 0))
    return idx, dist


# Finger chains knuckle, middle joint, tip (gears joint order; DESIGN §3).
FINGERS = (('index', 1, 2, 17), ('middle', 4, 5, 18), ('pinky', 7, 8, 20), ('ring', 10, 11, 19),
           ('thumb', 13, 14, 16))


def finger_split(e, gt, knuckle, middle, tip):
    """The tip's error (e: frames by 21 by 3) on the ground-truth finger's axes: |sideways|,
    |reach|, |sweep| and |e| per frame, for the frames whose finger bends enough to span a plane."""
    reach = gt[:, tip] - gt[:, knuckle]
    side = np.cross(gt[:, middle] - gt[:, knuckle], reach)
    ok = np.linalg.norm(side, axis=-1) > 1e-5
    side = side[ok] / np.linalg.norm(side[ok], axis=-1, keepdims=True)
    reach = reach[ok] / np.linalg.norm(reach[ok], axis=-1, keepdims=True)
    sweep = np.cross(side, reach)
    e = e[ok, tip]
    return np.stack([np.abs((e * side).sum(-1)), np.abs((e * reach).sum(-1)),
                     np.abs((e * sweep).sum(-1)), np.linalg.norm(e, axis=-1)], 1)


def split_clips(data, split):
    meta = json.load(open(os.path.join(data, 'dataset.json')))
    test = set(meta['splits'][split])
    out = []
    for shard in meta['shards']:
        d = os.path.join(data, 'shards', shard['name'])
        for name in sorted(os.listdir(d)):
            if name.endswith('_right.npz') and name.split('_g')[0] in test:
                out.append(os.path.join(d, name))
    return out


def raw_joints(args, clip):
    """The networks' raw joints of one clip, cached: (joints_init, joints)."""
    os.makedirs(args.cache, exist_ok=True)
    # Keyed by the clip (path and time), the model and the binary, so nothing stale is reused.
    key = '|'.join([os.path.abspath(clip), str(os.path.getmtime(clip)), str(args.model),
                    args.gears, str(os.path.getmtime(args.gears))])
    out = os.path.join(args.cache, hashlib.sha1(key.encode()).hexdigest()[:16] + '.npz')
    if not os.path.exists(out):
        cmd = [args.gears, 'synthesize', clip, '-o', out + '.tmp.npz', '--no-fit']
        if args.model:
            cmd += ['--model', args.model]
        subprocess.run(cmd, check=True, capture_output=True)
        os.replace(out + '.tmp.npz', out)
    res = np.load(out)
    return res['joints_init'].astype(float), res['joints'].astype(float)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('data', help='dataset directory (make-data output)')
    ap.add_argument('--split', default='test', help='dataset split (train, val, test)')
    ap.add_argument('--clips', type=int, default=40, help='clips, spread over the split')
    ap.add_argument('--near', type=float, default=0.03,
                    help='joints whose ground truth is within this many metres of the surface')
    ap.add_argument('--from-frame', type=int, default=30,
                    help='first frame of the split table (the whole clip counts in the first)')
    ap.add_argument('--cache', default=os.path.join(tempfile.gettempdir(), 'gears-error-directions'),
                    help='where the raw joints of each clip are kept between runs')
    ap.add_argument('--gears', default=DEFAULT_GEARS, help='the gears program (default: the build)')
    ap.add_argument('--model', default=None, help='checkpoint (default: the shipped model)')
    args = ap.parse_args()
    clips = split_clips(args.data, args.split)
    clips = [clips[i] for i in np.linspace(0, len(clips) - 1, min(args.clips, len(clips))).astype(int)]
    rng = np.random.default_rng(0)
    methods = ('JointInitNet alone', 'gears')
    split = {m: [] for m in methods}  # near joints from --from-frame: |e|, |e.n|, |e - (e.n)n|
    whole = {m: [] for m in methods}  # every joint and frame: |e| and |e| without e.n near
    tips = {m: {f[0]: [] for f in FINGERS} for m in methods}  # finger_split from --from-frame
    for clip in clips:
        task = np.load(clip)
        predictions = dict(zip(methods, raw_joints(args, clip)))
        v, f = load_obj(os.path.join(os.path.dirname(clip), str(task['obj_mesh'])))
        samples, normals = surface_samples(v, f, 40000, rng)
        R = rotation(task['obj_orient'].astype(float))
        t = task['obj_transl'].astype(float)

        def to_object(j):  # world joints (T by 21 by 3) into the object's frame
            return np.einsum('tji,tkj->tki', R, j - t[:, None])

        gt = to_object(task['joints'].astype(float))
        idx, dist = nearest(gt.reshape(-1, 3), samples)
        near = (dist < args.near).reshape(gt.shape[:2])
        late = np.zeros_like(near)
        late[args.from_frame:] = True
        n = normals[idx].reshape(gt.shape)
        for m in methods:
            e = to_object(predictions[m]) - gt
            normal = (e * n).sum(-1)
            across = e - normal[..., None] * n
            full = np.linalg.norm(e, axis=-1)
            sel = near & late
            split[m].append(np.stack([full[sel], np.abs(normal[sel]),
                                      np.linalg.norm(across[sel], axis=-1)], 1))
            whole[m].append(np.stack([full.ravel(),
                                      np.where(near, np.linalg.norm(across, axis=-1),
                                               full).ravel()], 1))
            for name, *chain in FINGERS:
                tips[m][name].append(finger_split(e[args.from_frame:], gt[args.from_frame:],
                                                  *chain))
    w = {m: np.concatenate(whole[m]).mean(0) for m in methods}
    base = w['JointInitNet alone'][0]
    print(f'{len(clips)} right-hand {args.split} clips; raw network joints (no fitting); the normal is '
          f"the object's at the ground-truth joint's closest surface point.")
    print()
    print(f'Every joint and frame; "normal removed": the error along the normal taken out of every '
          f'joint whose ground truth is within {1e3 * args.near:.0f} mm of the surface')
    print()
    print('| method | MPJPE (mm) | / JointInitNet alone | normal removed (mm) | / JointInitNet alone |')
    print('|---|---:|---:|---:|---:|')
    for m in methods:
        print(f'| {m} | {1e3 * w[m][0]:.2f} | {w[m][0] / base:.3f} | {1e3 * w[m][1]:.2f} | '
              f'{w[m][1] / base:.3f} |')
    print()
    print(f'Joints within {1e3 * args.near:.0f} mm of the surface, frames {args.from_frame}+')
    print()
    print('| method | joints | error (mm) | along the normal (mm) | across it (mm) |')
    print('|---|---:|---:|---:|---:|')
    for m in methods:
        a = np.concatenate(split[m])
        print(f'| {m} | {len(a)} | {1e3 * a[:, 0].mean():.2f} | {1e3 * a[:, 1].mean():.2f} | '
              f'{1e3 * a[:, 2].mean():.2f} |')
    print()
    print(f'Fingertips, frames {args.from_frame}+, on the ground-truth finger\'s axes (mean |part|)')
    print()
    print('| method | finger | frames | error (mm) | sideways (mm) | reach (mm) | sweep (mm) |')
    print('|---|---|---:|---:|---:|---:|---:|')
    for m in methods:
        for name, *_ in FINGERS:
            a = np.concatenate(tips[m][name])
            print(f'| {m} | {name} | {len(a)} | {1e3 * a[:, 3].mean():.2f} | '
                  f'{1e3 * a[:, 0].mean():.2f} | {1e3 * a[:, 1].mean():.2f} | '
                  f'{1e3 * a[:, 2].mean():.2f} |')


if __name__ == '__main__':
    main()
