#!/usr/bin/env bash
# Experiment (session 22): the shipped recipe run again with HEAD, and the README's tables
# re-measured with the current default fit (the fingers smoothed in the wrist frame since
# session 21). The shipped model was trained on data that HEAD no longer makes (the coarser SDF
# grid before session 18), so scripts/train-default no longer reproduces it; this runs
# scripts/train-default into RUN without shipping, then evaluates on RUN's test split, one
# thread each and side by side:
#   RUN/eval-new  the model trained here: gears, JointInitNet alone, relaxed hand, retrieval,
#                 the clips' own hands, iterative refinement x2
#   RUN/eval-old  the shipped model (assets/models) on the same clips, the same rows
# Every step resumes after a kill (make-data --resume, train --resume, eval's journal).
#
#   tools/analysis/remeasure_shipped.sh [RUN]      # default runs/s22
set -euo pipefail
cd "$(dirname "$0")/../.."
gears=build/apps/gears/gears
run=${1:-runs/s22}
GEARS_RUN="$run" GEARS_SHIP=0 scripts/train-default
ev() {
  OMP_NUM_THREADS=1 "$gears" eval --data "$run/data" --split test --baselines --iterative 2 \
    --no-progress "$@"
}
[[ -f "$run/eval-new/report.md" ]] || ev --model "$run/train/best.ckpt" -o "$run/eval-new" \
  > "$run/eval-new.log" 2>&1 &
[[ -f "$run/eval-old/report.md" ]] || ev --model assets/models/gears-cpu-small.ckpt \
  -o "$run/eval-old" > "$run/eval-old.log" 2>&1 &
wait
grep -h "^| gears \|^| JointInitNet" "$run"/eval-new/report.md "$run"/eval-old/report.md | head -4
