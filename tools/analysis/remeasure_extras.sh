#!/usr/bin/env bash
# Experiment (session 22), after tools/analysis/remeasure_shipped.sh, which found the model
# trained there behind the shipped one on RUN's test split (5.38 against 5.16 mm), so the
# shipped model stays: the README's other rows and tables for the shipped model
# (assets/models/gears-cpu-small.ckpt) with the current default fit:
#   RUN/eval-old-iterative   RUN's test split: the shipped model and its iterative refinement x2
#   RUN/eval-unknown-shape   RUN's test split with the hand shape withheld, the baselines
#                            (retrieval from RUN's training split), mesh metrics every 3rd frame
#   runs/s22-scans/eval      scripts/eval-real-scans: the three YCB scans, 16 grasps each made
#                            on this machine, retrieval from RUN's training split
# The first two side by side, one thread each. Every step resumes after a kill.
#
#   tools/analysis/remeasure_extras.sh [RUN]      # default runs/s22
set -euo pipefail
cd "$(dirname "$0")/../.."
gears=build/apps/gears/gears
run=${1:-runs/s22}
shipped=assets/models/gears-cpu-small.ckpt
ev() {
  OMP_NUM_THREADS=1 "$gears" eval --model "$shipped" --data "$run/data" --split test --no-truth \
    --no-progress "$@"
}
[[ -f "$run/eval-old-iterative/report.md" ]] ||
  ev --iterative 2 -o "$run/eval-old-iterative" > "$run/eval-old-iterative.log" 2>&1 &
[[ -f "$run/eval-unknown-shape/report.md" ]] ||
  ev --baselines --unknown-shape --frame-step 3 -o "$run/eval-unknown-shape" \
    > "$run/eval-unknown-shape.log" 2>&1 &
wait
GEARS_RUN=runs/s22-scans GEARS_RETRIEVAL_DATA="$run/data" scripts/eval-real-scans
grep -h "^| gears \|^| JointInitNet\|^| ablation" "$run"/eval-old-iterative/report.md \
  "$run"/eval-unknown-shape/report.md runs/s22-scans/eval/report.md
