#!/usr/bin/env bash
# Experiment (session 22), after tools/analysis/remeasure_shipped.sh: the README's other tables
# for the model trained there (RUN/train/best.ckpt), with the current default fit:
#   runs/s22-scans/eval            scripts/eval-real-scans: the three YCB scans, 16 grasps each
#                                  made on this machine, retrieval from RUN's training split
#   runs/s22-scans/eval-old        the shipped model (assets/models) on the same clips
#   RUN/eval-unknown-shape         RUN's test split with the hand shape withheld, mesh metrics
#                                  on every 3rd frame
# The last two side by side, one thread each. Every step resumes after a kill.
#
#   tools/analysis/remeasure_extras.sh [RUN]      # default runs/s22
set -euo pipefail
cd "$(dirname "$0")/../.."
gears=build/apps/gears/gears
run=${1:-runs/s22}
scans=runs/s22-scans
GEARS_RUN="$scans" GEARS_MODEL="$run/train/best.ckpt" GEARS_RETRIEVAL_DATA="$run/data" \
  scripts/eval-real-scans
[[ -f "$scans/eval-old/report.md" ]] ||
  OMP_NUM_THREADS=1 "$gears" eval --model assets/models/gears-cpu-small.ckpt --data "$scans/data" \
    --split all --baselines --no-retrieval --no-truth --no-progress -o "$scans/eval-old" \
    > "$scans/eval-old.log" 2>&1 &
[[ -f "$run/eval-unknown-shape/report.md" ]] ||
  OMP_NUM_THREADS=1 "$gears" eval --model "$run/train/best.ckpt" --data "$run/data" --split test \
    --baselines --unknown-shape --frame-step 3 --no-truth --no-progress \
    -o "$run/eval-unknown-shape" > "$run/eval-unknown-shape.log" 2>&1 &
wait
grep -h "^| gears \|^| JointInitNet" "$scans"/eval/report.md "$scans"/eval-old/report.md \
  "$run"/eval-unknown-shape/report.md
