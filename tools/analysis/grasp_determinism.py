#!/usr/bin/env python3
"""@brief Does a static grasp follow from its inputs? Pairs of grasps of one symmetric object.

Python 3 + numpy; calls the `gears` CLI. For a sphere every wrist pose is equivalent up to a
rotation about the centre; for an upright cylinder (axis z) up to a turn about z. After that
turn the wrist's place and orientation relative to the object are the whole input a learner
has (the hand shape aside). Pairs of grasps whose inputs nearly agree, and of the same type,
should then have the same fingers if the generator decides them from the inputs; their joint
distance (mean over the 21 joints, in the wrist frame) is the floor no learner goes below.

    gears grasp --kind cylinder --size 0.12 -o cyl.npz --count 1500 --seed 7 --max-batches 100
    /usr/bin/python3 tools/analysis/grasp_determinism.py cyl.npz --symmetry z

Input distance: wrist place (mm) + wrist orientation (degrees), after the canonical turn.
"""
import argparse
import os
import sys

import numpy as np

from hand_pose_cli import DEFAULT_GEARS, posed_joints


def rodrigues(r):
    th = np.linalg.norm(r)
    if th < 1e-12:
        return np.eye(3)
    k = r / th
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * kx + (1 - np.cos(th)) * kx @ kx


def mesh_centre(path):
    """Centre of an OBJ mesh's bounding box (the sphere's centre, the cylinder's axis)."""
    v = np.array([[float(x) for x in line.split()[1:4]] for line in open(path)
                  if line.startswith('v ')])
    return (v.min(0) + v.max(0)) / 2


def canonical_inputs(orient, joints, centre, symmetry):
    """Wrist place (from the object's centre) and orientation after the object's symmetry is
    taken out, and the joints in the wrist frame."""
    place, rot, local = [], [], []
    for r, j in zip(orient, joints):
        R = rodrigues(r.astype(float))
        w = j[0].astype(float) - centre
        if symmetry == 'sphere':  # only the centre in the wrist frame is left
            C = R.T
        else:  # turn about z so the wrist sits at azimuth 0
            phi = -np.arctan2(w[1], w[0])
            C = np.array([[np.cos(phi), -np.sin(phi), 0], [np.sin(phi), np.cos(phi), 0], [0, 0, 1]])
        place.append(C @ w)
        rot.append(C @ R)
        local.append((j - j[0]) @ R)  # R^T (j - wrist) per joint
    return np.array(place), np.array(rot), np.array(local)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0].replace('@brief ', ''))
    ap.add_argument('grasps', help='npz as `gears grasp` writes, of a sphere or upright cylinder')
    ap.add_argument('--symmetry', choices=['sphere', 'z'], required=True,
                    help="sphere: any rotation about the object's origin; z: turns about z")
    ap.add_argument('--gears', default=DEFAULT_GEARS, help='the gears executable')
    a = ap.parse_args()
    g = np.load(a.grasps)
    if np.any(g['betas'] != g['betas'][0]):
        sys.exit('grasp_determinism: the grasps differ in hand shape; make them with the mean '
                 'hand (gears grasp without --betas-std)')
    joints = posed_joints(a.gears, hand_orient=g['orient'], hand_pose=g['pose'],
                          hand_transl=g['transl'], hand_betas=g['betas'][0])
    mesh = os.path.join(os.path.dirname(os.path.abspath(a.grasps)), str(g['obj_mesh']))
    place, rot, local = canonical_inputs(g['orient'], joints, mesh_centre(mesh), a.symmetry)
    d_place = np.linalg.norm(place[:, None] - place[None], axis=2) * 1000
    if a.symmetry == 'sphere':
        d_in = d_place  # the orientation is the frame itself
    else:
        tr = np.einsum('aij,bij->ab', rot, rot)
        d_in = d_place + np.degrees(np.arccos(np.clip((tr - 1) / 2, -1, 1)))
    d_joints = np.linalg.norm(local[:, None] - local[None], axis=3).mean(2) * 1000
    same = g['type'][:, None] == g['type'][None]
    iu = np.triu_indices(len(place), 1)
    kinds = {t: int((g['type'] == t).sum()) for t in sorted(set(g['type']))}
    print(f'{len(place)} grasps {kinds}; input distance = place mm'
          + ('' if a.symmetry == 'sphere' else ' + orientation degrees'))
    print('| input distance | same type | pairs | joint distance mean mm | median mm |')
    print('|---|---|---:|---:|---:|')
    for lo, hi in ((0, 3), (3, 6), (6, 10), (10, 20), (20, 40)):
        for st in (True, False):
            m = (d_in[iu] >= lo) & (d_in[iu] < hi) & (same[iu] == st)
            if m.any():
                s = d_joints[iu][m]
                print(f'| {lo}–{hi} | {"yes" if st else "no"} | {m.sum()} | {s.mean():.2f} | '
                      f'{np.median(s):.2f} |')


if __name__ == '__main__':
    main()
