#!/usr/bin/env python3
"""Drive `gears stream` live from another program: send one frame at a time, read each hand
pose as soon as gears has it. Standard library only.

    gears grasp --kind bottle --size 0.2 --count 0 -o my/bottle.npz      # writes my/bottle.obj
    python3 examples/reach_task.py my/bottle.obj -o my/task.json
    python3 examples/stream_client.py my/task.json --gears build/apps/gears/gears

The frames here come from a task file at its frame rate (--realtime) or as fast as gears takes
them; in a VR or teleoperation program they come from the tracker. Every frame written to gears'
stdin is one JSON line (metres, axis-angle, world z up); gears answers each frame with one JSON
line once it is final, at most 30 frames later with `gears stream`'s default `--lookahead 0`
(one 30-frame window; 59 with `--lookahead -1`, which also waits for the trajectory features'
1 s look-ahead), and the rest when stdin closes: those last frames have `answered_at` null, as
no input frame made them final.

Prints, per answered frame, how many frames after it arrived gears answered it (gears says which
input frame made it final: `answered_at`), and the index fingertip's position; at the end the
largest such delay.
"""
import argparse
import json
import os
import subprocess
import sys
import threading
import time


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('task', help='a task .json (examples/reach_task.py writes one)')
    p.add_argument('--gears', default='gears', help='the gears program (default: gears on PATH)')
    p.add_argument('--realtime', action='store_true', help="send frames at the task's rate")
    p.add_argument('--no-fit', action='store_true', help='joints only (faster)')
    a = p.parse_args()

    if not a.task.lower().endswith('.json'):
        p.error('%s: give a task .json (an .npz task: gears synthesize reads it offline)' % a.task)
    try:
        with open(a.task) as f:
            task = json.load(f)
    except (OSError, ValueError) as e:
        p.error('%s: %s' % (a.task, e))
    missing = [k for k in ('obj_mesh', 'wrist_pos', 'wrist_orient', 'obj_transl', 'obj_orient')
               if k not in task]
    if missing:
        p.error('%s: no key %s' % (a.task, ', '.join("'%s'" % k for k in missing)))
    mesh = os.path.join(os.path.dirname(os.path.abspath(a.task)), task['obj_mesh'])
    cmd = [a.gears, '-q', 'stream', '--mesh', mesh, '--side', task.get('side', 'right'),
           '--fps', str(task.get('fps', 30.0)), '--unit', task.get('obj_mesh_unit', 'm')]
    if task.get('hand_betas'):  # the hand's known shape, as gears synthesize takes it
        cmd += ['--betas', ','.join('%.7g' % b for b in task['hand_betas'])]
    if a.no_fit:
        cmd.append('--no-fit')
    try:
        gears = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                 bufsize=1)
    except OSError as e:
        p.error('cannot run %s (%s); give the gears program with --gears, e.g. '
                'build/apps/gears/gears' % (a.gears, e.strerror))

    delays, at_end = [], []

    def read_answers():
        for line in gears.stdout:
            frame = json.loads(line)
            tip = ' '.join('%.3f' % x for x in frame['joints'][17])  # DESIGN §3: tips 16-20
            if frame['answered_at'] is None:  # finished by the end of the stream
                at_end.append(frame['frame'])
                print('frame %3d  answered at the end of the stream  index tip %s' % (frame['frame'], tip))
            else:
                delays.append(frame['answered_at'] - frame['frame'])
                print('frame %3d  answered %2d frames later  index tip %s' % (frame['frame'], delays[-1], tip))

    reader = threading.Thread(target=read_answers)
    reader.start()
    period = 1.0 / task.get('fps', 30.0)
    try:
        for k in range(len(task['wrist_pos'])):
            line = {key: task[key][k]
                    for key in ('wrist_pos', 'wrist_orient', 'obj_transl', 'obj_orient')}
            gears.stdin.write(json.dumps(line) + '\n')
            gears.stdin.flush()
            if a.realtime:
                time.sleep(period)
        gears.stdin.close()  # end of the stream: gears answers the frames still open
    except BrokenPipeError:  # gears stopped (a bad frame, a bad mesh): its message says why
        pass
    reader.join()
    if gears.wait() != 0:
        sys.exit('stream_client: gears stream failed (its message is above)')
    print('%d frames answered while streaming (the largest delay %d frames), %d at the end' %
          (len(delays), max(delays) if delays else 0, len(at_end)))


if __name__ == '__main__':
    main()
