#!/usr/bin/env bash
# Experiment (session 22): `gears adapt` with its defaults (240 grasps, one right-hand reach each,
# 8 epochs) on each of the three YCB scans, then the shipped model and each scan's adapted model
# on the scan clips of tools/analysis/remeasure_extras.sh (runs/s22-scans/data, grasps made by
# scripts/eval-real-scans: none of them an adaptation grasp), with the current default fit:
# gears, gears adapted, JointInitNet alone, mesh metrics on every frame.
#
#   tools/analysis/adapt_scans_s22.sh [OUT]      # default runs/s22-adapt
set -euo pipefail
cd "$(dirname "$0")/../.."
gears=build/apps/gears/gears
out=${1:-runs/s22-adapt}
mkdir -p "$out"
for mesh in ../shared/data/ycb/*/textured.obj; do
  name=$(basename "$(dirname "$mesh")")
  [[ -f "$out/$name.ckpt" ]] ||
    "$gears" -q adapt "$mesh" -o "$out/$name.ckpt" --threads 2 > "$out/$name.log" 2>&1
done
"$gears" eval --data runs/s22-scans/data --split all --adapted "$out" --baselines \
  --no-retrieval --no-truth --no-progress -o "$out/eval" > "$out/eval.log" 2>&1
grep -h "^| gears\|^| JointInitNet" "$out/eval/report.md" | head -3
