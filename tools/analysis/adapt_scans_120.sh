#!/usr/bin/env bash
# Experiment (session 20, issue 6): the three YCB scans of object_adaptation.sh adapted with the
# recipe of adapt_default_test.sh (120 grasps, one right-hand reach each, 6 epochs) instead of
# 40 grasps, evaluated on the same test clips (OUT/<scan>/test-data of object_adaptation.sh).
#
#   tools/analysis/adapt_scans_120.sh [OUT]      (OUT: object_adaptation.sh's folder)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-runs/s20-adapt}
gears=build/apps/gears/gears
declare -A mesh=([ycb-mustard]=../shared/data/ycb/006_mustard_bottle/textured.obj
                 [ycb-mug]=../shared/data/ycb/025_mug/textured.obj
                 [ycb-drill]=../shared/data/ycb/035_power_drill/textured.obj)
for name in ycb-mustard ycb-mug ycb-drill; do
  dir="$out/$name"
  [[ -f "$dir/adapt120.ckpt" ]] || "$gears" -q adapt "${mesh[$name]}" -o "$dir/adapt120.ckpt" \
    --grasps 120 --sequences-per-grasp 1 --no-left --epochs 6 --threads 2 >"$dir/adapt120.log" 2>&1
  [[ -f "$dir/eval-adapted120/report.json" ]] || "$gears" eval --model "$dir/adapt120.ckpt" \
    --data "$dir/test-data" --split all --no-truth --no-retrieval --frame-step 5 --no-progress \
    -o "$dir/eval-adapted120" >"$dir/eval-adapted120.log" 2>&1
  echo "$name: $(grep -A3 '^| method' "$dir/eval-adapted120/report.md" | sed -n 3p)"
done
