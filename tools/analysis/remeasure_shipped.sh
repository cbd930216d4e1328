#!/usr/bin/env bash
# Experiment (session 22): the README's table of the shipped model re-measured with the
# current default fit (the fingers smoothed in the wrist frame since session 21) on the
# default dataset as the current recipe makes it (scripts/train-default's make-data line:
# 192 objects, 8 grasps each, --seed 2024, the 2.5 mm SDF grid since session 18), test split:
# gears, its JointInitNet alone, the relaxed hand, retrieval from the training split, the
# clips' own hands and iterative refinement x2, mesh metrics on every frame. Both steps resume
# after a kill (make-data --resume, eval's journal).
#
#   tools/analysis/remeasure_shipped.sh [RUN]      # default runs/s22-default
set -euo pipefail
cd "$(dirname "$0")/../.."
gears=build/apps/gears/gears
run=${1:-runs/s22-default}
mkdir -p "$run"
resume=()
[[ -f "$run/data/dataset.json" ]] && resume=(--resume)
"$gears" make-data -o "$run/data" --objects 192 --grasps-per-object 8 --seed 2024 "${resume[@]}"
"$gears" eval --model assets/models/gears-cpu-small.ckpt --data "$run/data" --split test \
  --baselines --iterative 2 -o "$run/eval"
