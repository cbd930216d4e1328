"""Blender's glTF round trip of a gears rig, for tests/hand/data/blender_reexport.glb.

Imports a .glb in Blender, moves every top-level object by DX metres along x (an animator's
edit), and exports the scene as .glb again with Blender's defaults. Blender's importer
re-orients bones and its exporter writes the new bone frames, which is what gears task has to
see through. Run with Blender (Debian: apt-get install blender; 3.4 was used):

  gears export tests/hand/data/blender_reexport_source.npz -o rig.glb --rig --no-joints --no-figures
  blender -b --python tools/blender/reexport.py -- rig.glb tests/hand/data/blender_reexport.glb 0.03
"""
import sys

import bpy
import numpy

numpy.bool = bool  # Debian's Blender 3.4 glTF add-on still uses numpy.bool (gone in numpy 1.24)

src, dst, dx = sys.argv[sys.argv.index('--') + 1:][:3]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.context.scene.render.fps = 30  # gears exports 30 fps; Blender's default 24 would resample
bpy.ops.import_scene.gltf(filepath=src)
for ob in bpy.data.objects:
    if ob.parent is None:
        ob.location.x += float(dx)
bpy.ops.export_scene.gltf(filepath=dst, export_format='GLB')
