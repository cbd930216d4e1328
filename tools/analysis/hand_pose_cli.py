"""@brief Joints of hands given by DESIGN §4's hand keys, posed by the `gears hand pose` CLI.

Shared by the analysis tools in this folder (Python 3 + numpy).
"""
import os
import subprocess
import tempfile

import sys

import numpy as np

DEFAULT_GEARS = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'build',
                             'apps', 'gears', 'gears')


def posed_joints(gears, **hand_keys):
    """(T, 21, 3) joints of the hand keys (hand_orient (T,3), hand_pose (T,45), optional
    hand_transl (T,3) and hand_betas (S,)), posed by `gears hand pose` with the default hand."""
    with tempfile.TemporaryDirectory() as tmp:
        params, out = os.path.join(tmp, 'params.npz'), os.path.join(tmp, 'joints.npz')
        np.savez(params, **{k: np.asarray(v, dtype=np.float32) for k, v in hand_keys.items()})
        subprocess.run([gears, '-q', 'hand', 'pose', params, '-o', out], check=True)
        return np.load(out)['joints'].reshape(-1, 21, 3)


if __name__ == '__main__':
    sys.exit('hand_pose_cli.py is a module of the analysis tools in this folder (posed_joints), '
             'not a program; run error_directions.py or reach_floor.py')
