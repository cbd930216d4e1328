#!/usr/bin/env bash
# Experiment (session 22): the shipped recipe run again with HEAD, and the README's tables
# re-measured with the current default fit (the fingers smoothed in the wrist frame since
# session 21). The shipped model was trained on data that HEAD no longer makes (the coarser SDF
# grid before session 18), so scripts/train-default no longer reproduces it. This runs
# scripts/train-default into RUN without shipping (its eval, RUN/eval: the model trained here,
# JointInitNet alone, the relaxed hand, retrieval and the clips' own hands), then two evals on
# the same test split side by side, one thread each:
#   RUN/eval-old        the shipped model (assets/models) and its JointInitNet alone
#   RUN/eval-iterative  the model trained here and its iterative refinement x2
# Every step resumes after a kill (make-data --resume, train --resume, eval's journal).
#
#   tools/analysis/remeasure_shipped.sh [RUN]      # default runs/s22
set -euo pipefail
cd "$(dirname "$0")/../.."
gears=build/apps/gears/gears
run=${1:-runs/s22}
GEARS_RUN="$run" GEARS_SHIP=0 scripts/train-default
ev() {
  OMP_NUM_THREADS=1 "$gears" eval --data "$run/data" --split test --no-truth --no-progress "$@"
}
[[ -f "$run/eval-old/report.md" ]] ||
  ev --model assets/models/gears-cpu-small.ckpt --baselines --no-retrieval -o "$run/eval-old" \
    > "$run/eval-old.log" 2>&1 &
[[ -f "$run/eval-iterative/report.md" ]] ||
  ev --model "$run/train/best.ckpt" --iterative 2 -o "$run/eval-iterative" \
    > "$run/eval-iterative.log" 2>&1 &
wait
grep -h "^| gears \|^| JointInitNet\|^| ablation" "$run"/eval/report.md "$run"/eval-old/report.md \
  "$run"/eval-iterative/report.md
