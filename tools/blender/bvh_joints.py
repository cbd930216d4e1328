"""Where Blender's BVH importer puts a BVH's joints: every frame's bone heads, as JSON.

  blender -b --python tools/blender/bvh_joints.py -- IN.bvh OUT.json

OUT.json maps each frame (from 1) to {bone name: [x, y, z]} in Blender's world (z up, metres:
the importer turns BVH's y up into z up and gears' centimetres back into metres here).
tests/e2e/blender_test.cpp compares them with gears' own joints.
"""
import builtins
import json
import sys

import bpy

_open = builtins.open
# Debian's Blender 3.4 BVH add-on opens files with mode 'rU', which Python 3.11 refuses.
builtins.open = lambda f, mode='r', *a, **k: _open(f, mode.replace('U', ''), *a, **k)

src, dst = sys.argv[sys.argv.index('--') + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=src, global_scale=0.01, frame_start=1, update_scene_fps=True,
                        update_scene_duration=True)
armature = [o for o in bpy.data.objects if o.type == 'ARMATURE'][0]
scene = bpy.context.scene
out = {}
for f in range(scene.frame_start, scene.frame_end + 1):
    scene.frame_set(f)
    out[f] = {b.name: list(armature.matrix_world @ b.head) for b in armature.pose.bones}
json.dump(out, _open(dst, 'w'))
