#!/usr/bin/env python3
"""@brief The part of a dataset's MPJPE that no method can remove: the reach's random start.

Python 3 + numpy; calls the `gears` CLI. Sequence synthesis (paper §3.5, docs/DATA.md) starts
each reach from the mean hand pose plus Gaussian noise that no input shows. This oracle knows
each clip's grasp exactly and reaches it from the noise-free mean pose along the same time
warp; its error against the ground truth is that noise alone (zero from the grasp frame on).
Printed beside gears and JointInitNet alone when given an eval report on the same clips.

    /usr/bin/python3 tools/analysis/reach_floor.py runs/big/data --report REPORT_DIR/report.csv

Right-hand clips only (the left ones are their mirror images and score the same).
"""
import argparse
import csv
import json
import os

import numpy as np

from hand_pose_cli import DEFAULT_GEARS, posed_joints


def quat(aa):
    th = np.linalg.norm(aa, axis=-1, keepdims=True)
    axis = np.where(th > 1e-12, aa / np.maximum(th, 1e-12), 0)
    return np.concatenate([np.cos(th / 2), axis * np.sin(th / 2)], -1)


def axis_angle(q):
    q = q * np.where(q[..., :1] < 0, -1, 1)
    s = np.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    th = 2 * np.arctan2(s, q[..., :1])
    return np.where(s > 1e-12, q[..., 1:] / np.maximum(s, 1e-12) * th, 0)


def slerp(a, b, w):
    """Per-joint slerp between axis-angle arrays a and b (J by 3) at weight w."""
    qa, qb = quat(a), quat(b)
    d = (qa * qb).sum(-1, keepdims=True)
    qb, d = np.where(d < 0, -qb, qb), np.abs(d)
    om = np.arccos(np.clip(d, -1, 1))
    so = np.sin(om)
    ka = np.where(so > 1e-6, np.sin((1 - w) * om) / np.maximum(so, 1e-9), 1 - w)
    kb = np.where(so > 1e-6, np.sin(w * om) / np.maximum(so, 1e-9), w)
    return axis_angle(ka * qa + kb * qb)


def min_jerk(u):
    return u ** 3 * (10 + u * (-15 + 6 * u))


def mean_pose(hand_file):
    """The hand's mean pose as sequence synthesis takes it (mean_hand_pose): MANO's hands_mean,
    else the open hand's slight curl."""
    h = np.load(hand_file)
    if 'hands_mean' in h.files and h['hands_mean'].size == 45:
        return h['hands_mean'].reshape(15, 3).astype(float)
    p = np.zeros((15, 3))
    p[:12, 2] = 0.15
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0].replace('@brief ', ''))
    ap.add_argument('data', help='the gears dataset folder the report was made on')
    ap.add_argument('--report', help="report.csv of `gears eval`: its clips and their MPJPE")
    ap.add_argument('--split', default='test', help='without --report: the clips of this split')
    ap.add_argument('--gears', default=DEFAULT_GEARS, help='the gears executable')
    a = ap.parse_args()
    settings = json.load(open(os.path.join(a.data, 'dataset.json')))['generator']['settings']
    ease = settings['sequence']['ease']
    mean = mean_pose(os.path.join(a.data, 'hand', 'right.npz'))
    index, report = {}, {}
    for shard in sorted(os.listdir(os.path.join(a.data, 'shards'))):
        for s in json.load(open(os.path.join(a.data, 'shards', shard, 'index.json')))['sequences']:
            index[s['file']] = s['grasp_frame']
            if not a.report and s['split'] == a.split and s['side'] == 'right':
                report[s['file']] = {}
    if a.report:
        for r in csv.DictReader(open(a.report)):
            if r['level'] == 'sequence' and r['sequence'].endswith('_right.npz'):
                report.setdefault(r['sequence'], {})[r['method']] = float(r['mpjpe_mm'])
    if not report:
        raise SystemExit(f'reach_floor: no right-hand clips in {a.report or a.split}')
    curves, rows = [], []
    for seq in sorted(report):
        g = np.load(os.path.join(a.data, seq))
        T, gf = g['joints'].shape[0], index[seq]
        pose = g['hand_pose'].reshape(T, 15, 3).astype(float)
        for t in range(gf):
            u = t / gf
            pose[t] = slerp(mean, pose[gf], min_jerk(u) if ease else u)
        j = posed_joints(a.gears, hand_betas=g['hand_betas'], hand_orient=g['hand_orient'],
                         hand_pose=pose.reshape(T, 45), hand_transl=g['hand_transl'])
        e = np.linalg.norm(j - g['joints'].reshape(T, 21, 3), axis=2).mean(1) * 1000
        curves.append(e)
        rows.append((e.mean(), report[seq].get('gears'), report[seq].get('JointInitNet alone')))
    c = np.array(curves)
    o = np.mean([r[0] for r in rows])
    print(f'{len(rows)} right-hand clips: reach-noise floor {o:.4f} mm')
    if a.report:
        gr, ji = (np.mean([r[i] for r in rows]) for i in (1, 2))
        print(f'  gears {gr:.2f} mm, JointInitNet alone {ji:.2f} mm '
              f'(floor / JointInitNet alone = {o / ji:.3f})')
    edges = sorted({min(e, c.shape[1]) for e in (0, 10, 20, 30, c.shape[1])})
    for lo, hi in zip(edges, edges[1:]):
        print(f'  frames {lo}-{hi - 1}: floor {c[:, lo:hi].mean():.4f} mm')


if __name__ == '__main__':
    main()
