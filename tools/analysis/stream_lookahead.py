#!/usr/bin/env python3
"""How much `gears stream --lookahead L` costs: MPJPE against the clips' own hands, and the
largest delay between a frame's arrival and its answer, for several L on a dataset's test clips.

    python3 tools/analysis/stream_lookahead.py --data runs/s22/data --clips 24 --gears build/apps/gears/gears

Every `--clips`-th right-hand clip of the test split (objects never seen in training) is piped
through `gears stream` frame by frame with the clip's hand shape (--betas), as a live user with a
calibrated hand would; fitting on unless --no-fit. Session 24 measured (runs/s22/data, 24 clips):
fitted, L = -1 (all: equal to offline synthesis) 4.97 mm and 58 frames, L = 15 4.97 mm and 43,
L = 0 4.96 mm and 29.
"""
import argparse
import glob
import json
import os
import subprocess

import numpy as np

from hand_pose_cli import DEFAULT_GEARS


def test_clips(data, count):
    d = json.load(open(os.path.join(data, 'dataset.json')))
    test = set(d['splits']['test'])
    clips = [f for f in sorted(glob.glob(os.path.join(data, 'shards', '*', '*_right.npz')))
             if os.path.basename(f).split('_g')[0] in test]
    return clips[::max(1, len(clips) // count)][:count]


def stream(gears, clip, lookahead, fit):
    z = np.load(clip)
    mesh = os.path.normpath(os.path.join(os.path.dirname(clip), str(z['obj_mesh'])))
    frames = '\n'.join(json.dumps({k: z[k][t].tolist() for k in
                                   ('wrist_pos', 'wrist_orient', 'obj_transl', 'obj_orient')})
                       for t in range(len(z['wrist_pos'])))
    cmd = [gears, '-q', 'stream', '--mesh', mesh, '--lookahead', str(lookahead),
           '--betas', ','.join('%.7g' % b for b in z['hand_betas'])] + ([] if fit else ['--no-fit'])
    lines = [json.loads(l) for l in subprocess.run(cmd, input=frames, capture_output=True,
                                                   text=True, check=True).stdout.splitlines()]
    joints = np.array([l['joints'] for l in lines])
    error = np.linalg.norm(joints - z['joints'].reshape(-1, 21, 3), axis=-1).mean()
    delay = max([l['answered_at'] - l['frame'] for l in lines if l['answered_at'] is not None] or [0])
    return error, delay


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--data', required=True, help='a gears dataset (make-data)')
    p.add_argument('--clips', type=int, default=24, help='test clips, spread over the split')
    p.add_argument('--gears', default=DEFAULT_GEARS, help='the gears program (default: the build)')
    p.add_argument('--lookahead', type=int, nargs='+', default=[-1, 15, 0],
                   help='values of gears stream --lookahead to measure (-1: all future frames)')
    p.add_argument('--no-fit', action='store_true', help='joints of the networks, no hand fit')
    a = p.parse_args()
    clips = test_clips(a.data, a.clips)
    print('| lookahead | MPJPE (mm) | largest delay (frames) |\n|---:|---:|---:|')
    for L in a.lookahead:
        runs = [stream(a.gears, c, L, not a.no_fit) for c in clips]
        print('| %s | %.2f | %d |' % ('all' if L < 0 else L, 1e3 * np.mean([r[0] for r in runs]),
                                      max(r[1] for r in runs)), flush=True)


if __name__ == '__main__':
    main()
