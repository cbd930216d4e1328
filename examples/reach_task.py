#!/usr/bin/env python3
"""A synthesis task of your own, as JSON: a right (or left) hand reaches for an upright object
(a bottle, a can), holds it and lifts it. Standard library only.

    gears grasp --kind bottle --size 0.2 --count 0 -o my/bottle.npz      # writes my/bottle.obj
    python3 examples/reach_task.py my/bottle.obj -o my/task.json
    gears synthesize my/task.json -o my/hand.npz --glb my/hand.glb
    gears view my/hand.glb

The object stands upright (z up) on the table at the origin. From an .obj mesh the script reads
where: it moves the mesh (obj_transl) so that its lowest point is on z = 0 and the middle of its
cross-section at grasp height is over the origin, and takes the radius there (half its depth
along y, the way the palm comes in). For other mesh formats give --radius; the mesh is then
taken to stand at the origin as it is.

A mesh in centimetres or millimetres (a scan, a CAD export) stays as it is: give --unit cm or mm,
and the task says so to gears (obj_mesh_unit).

The task's keys (docs: README "Your own scene"; DESIGN §3-4): fps, side, obj_mesh (relative to
the JSON file), obj_mesh_unit when not metres, and per frame obj_transl, obj_orient, wrist_pos,
wrist_orient, in metres and axis-angle, world z up. The hand's own rest frame has the fingers along -x, the thumb along +z
and the palm facing -y; here the wrist is turned by 180 degrees about z, so the palm faces +y
(the object), the fingers point along +x and the thumb up.
"""
import argparse
import json
import math
import os


def smoothstep(s):
    s = min(max(s, 0.0), 1.0)
    return s * s * (3 - 2 * s)


METRES_PER_UNIT = {"m": 1.0, "cm": 0.01, "mm": 0.001}


MESH_EXTENSIONS = (".obj", ".ply", ".stl", ".off", ".gltf", ".glb")  # what gears reads


def read_obj(path, unit="m"):
    """The vertex positions (metres) and the polygons (vertex indices) of an .obj file."""
    s = METRES_PER_UNIT[unit]
    vertices, polygons = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                vertices.append(tuple(s * float(c) for c in line.split()[1:4]))
            elif line.startswith("f "):
                ids = [int(w.split("/")[0]) for w in line.split()[1:]]
                polygons.append([i - 1 if i > 0 else len(vertices) + i for i in ids])
    if not vertices:
        raise SystemExit(f"reach_task: {path} has no vertices ('v' lines); is it an .obj mesh?")
    return vertices, polygons


def cross_section(vertices, polygons, z):
    """Points of the mesh's cross-section at height z: where its edges cross the plane, and the
    vertices within 1 cm of it (a coarse mesh may have no vertex near z at all)."""
    points = [v for v in vertices if abs(v[2] - z) < 0.01]
    for poly in polygons:
        for a, b in zip(poly, poly[1:] + poly[:1]):
            p, q = vertices[a], vertices[b]
            if (p[2] - z) * (q[2] - z) < 0:
                s = (z - p[2]) / (q[2] - p[2])
                points.append(tuple(p[c] + s * (q[c] - p[c]) for c in range(3)))
    return points


def placement(vertices, polygons, height):
    """(offset, radius, height): the translation that puts the mesh's lowest point on z = 0 and
    the middle of its cross-section at `height` (None: 40 % of its height, at most 8 cm) over
    the origin; that cross-section's half-depth along y; the grasp height used."""
    zmin = min(v[2] for v in vertices)
    top = max(v[2] for v in vertices) - zmin
    if not 0.01 <= top <= 2.0:
        raise SystemExit(f"reach_task: the mesh is {top:g} m tall; objects a hand grasps are 1 cm "
                         "to 2 m tall: give the mesh's unit (--unit cm or mm) or convert it to "
                         "metres")
    if height is None:
        height = min(0.08, 0.4 * top)
    if not 0 < height < top:
        raise SystemExit(f"reach_task: --height {height} m is outside the object (0 to {top:.3f} m)")
    band = cross_section(vertices, polygons, zmin + height)
    if not band:
        raise SystemExit(f"reach_task: the mesh has no surface at {height:g} m up; give --height")
    xs, ys = [v[0] for v in band], [v[1] for v in band]
    cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    return [-cx, -cy, -zmin], (max(ys) - min(ys)) / 2, height


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mesh", help="the object's mesh (upright, z up)")
    ap.add_argument("--unit", choices=sorted(METRES_PER_UNIT), default="m",
                    help="length unit of the mesh file (default m)")
    ap.add_argument("-o", "--output", required=True, help="task .json to write")
    ap.add_argument("--radius", type=float,
                    help="the object's radius at grasp height, m (the palm stops 1.5 cm from it; "
                         "default: read from an .obj mesh)")
    ap.add_argument("--height", type=float,
                    help="grasp height above the table, m (default: 40 %% of the object's height, "
                         "at most 8 cm; 8 cm without an .obj mesh)")
    ap.add_argument("--frames", type=int, default=60, help="frames at 30 fps (reach 2/3, then lift)")
    ap.add_argument("--side", choices=["right", "left"], default="right",
                    help="which hand (a left hand is the right one mirrored in x)")
    a = ap.parse_args()
    if a.frames < 10:
        ap.error("--frames must be at least 10")
    if not os.path.isfile(a.mesh):
        ap.error(f"{a.mesh} " + ("is a folder" if os.path.isdir(a.mesh) else "does not exist") +
                 "; give the object's mesh file")
    if not a.mesh.lower().endswith(MESH_EXTENSIONS):
        ap.error(f"{a.mesh} is not a mesh gears reads ({', '.join(MESH_EXTENSIONS)})")
    if a.radius is not None and not 0 < a.radius < 1:
        ap.error(f"--radius is in metres, from 0 to 1 m (a hand-held object), got {a.radius:g}")
    if a.height is not None and not 0 < a.height < 2:
        ap.error(f"--height is in metres, from 0 to 2 m, got {a.height:g}")
    if not a.output.lower().endswith(".json"):
        ap.error(f"-o {a.output}: the task is written as JSON; name it .json")
    out_dir = os.path.dirname(os.path.abspath(a.output))
    if os.path.isdir(a.output) or not os.path.isdir(out_dir):
        ap.error(f"cannot write {a.output}: " + ("it is a folder" if os.path.isdir(a.output)
                                                 else f"folder {out_dir} does not exist"))

    offset, radius, height = [0.0, 0.0, 0.0], a.radius, a.height
    if a.mesh.lower().endswith(".obj"):
        offset, mesh_radius, height = placement(*read_obj(a.mesh, a.unit), a.height)
        radius = mesh_radius if a.radius is None else a.radius
    elif a.radius is None:
        ap.error("--radius is needed for a mesh that is not an .obj file")
    height = 0.08 if height is None else height

    T, fps = a.frames, 30.0
    reach_end, lift = int(round(0.6 * T)), 0.10
    # Held: the knuckles beside the object (the wrist 11 cm behind its axis along the fingers)
    # and the palm 1.5 cm from its surface, so the fingers can wrap around it.
    wrist_held = [-0.11, -(radius + 0.015), height]
    back = 0.25                                           # the reach starts 25 cm back along -y
    # A left hand mirrors the right one in x: positions (x, y, z) -> (-x, y, z), rotations
    # R -> M R M with M = diag(-1, 1, 1), i.e. axis-angle (x, y, z) -> (x, -y, -z) (DESIGN §3).
    mx = -1.0 if a.side == "left" else 1.0
    task = {"fps": fps, "side": a.side,
            "obj_mesh": os.path.relpath(os.path.abspath(a.mesh),
                                        os.path.dirname(os.path.abspath(a.output))),
            "obj_transl": [], "obj_orient": [], "wrist_pos": [], "wrist_orient": []}
    if a.unit != "m":
        task["obj_mesh_unit"] = a.unit
    for t in range(T):
        approach = 1.0 - smoothstep(t / reach_end)
        up = lift * smoothstep((t - reach_end - 3) / max(1, T - reach_end - 6))
        task["obj_transl"].append([offset[0], offset[1], offset[2] + up])
        task["obj_orient"].append([0.0, 0.0, 0.0])
        task["wrist_pos"].append(
            [mx * wrist_held[0], wrist_held[1] - back * approach, wrist_held[2] + up])
        task["wrist_orient"].append([0.0, 0.0, mx * math.pi])
    with open(a.output, "w") as f:
        json.dump(task, f)
    print(f"reach_task: wrote {a.output} ({T} frames, {a.side} hand; mesh {task['obj_mesh']}, "
          f"grasped {100 * height:.1f} cm up where its radius is {100 * radius:.1f} cm)")


if __name__ == "__main__":
    main()
