#!/usr/bin/python3
"""Table of tools/analysis/object_adaptation.sh's reports: per object and pooled over frames.

    /usr/bin/python3 tools/analysis/object_adaptation_table.py OUT
"""
import argparse
import json
import pathlib

ROWS = [("shipped", "gears", "gears (shipped)"),
        ("shipped", "JointInitNet alone", "JointInitNet alone"),
        ("adapted", "gears", "gears, adapted to the object"),
        ("shipped", "nearest neighbour", "retrieval from the adapt grasps"),
        ("shipped", "relaxed hand", "relaxed hand")]


def overall(report):
    return {s["method"]: s for s in report["overall"]}


def main(out):
    objects = sorted(p for p in pathlib.Path(out).iterdir()
                     if (p / "eval-adapted" / "report.json").is_file())
    pooled = {}
    print("| object | " + " | ".join(label for _, _, label in ROWS) + " | adapted / init |")
    print("|---|" + "---:|" * (len(ROWS) + 1))
    for d in objects:
        reports = {k: overall(json.loads((d / f"eval-{k}" / "report.json").read_text()))
                   for k in ("shipped", "adapted")}
        cells = []
        for which, method, label in ROWS:
            s = reports[which].get(method)
            if s is None:
                cells.append("–")
                continue
            cells.append(f"{s['mpjpe_mm']:.2f}")
            acc = pooled.setdefault(label, [0.0, 0, 0.0, 0])
            acc[0] += s["mpjpe_mm"] * s["frames"]
            acc[1] += s["frames"]
            if s["held_frames"]:
                acc[2] += s["mpjpe_held_mm"] * s["held_frames"]
                acc[3] += s["held_frames"]
        init = reports["shipped"]["JointInitNet alone"]["mpjpe_mm"]
        ratio = reports["adapted"]["gears"]["mpjpe_mm"] / init
        print(f"| {d.name} | " + " | ".join(cells) + f" | {ratio:.3f} |")
    print()
    print("| method | MPJPE (mm) | / JointInitNet alone | MPJPE held (mm) | frames |")
    print("|---|---:|---:|---:|---:|")
    base = pooled["JointInitNet alone"][0] / pooled["JointInitNet alone"][1]
    for _, _, label in ROWS:
        if label not in pooled:
            continue
        s, n, sh, nh = pooled[label]
        held = f"{sh / nh:.2f}" if nh else "–"
        print(f"| {label} | {s / n:.2f} | {s / n / base:.3f} | {held} | {n} |")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", help="the OUT folder of tools/analysis/object_adaptation.sh")
    main(ap.parse_args().out)
