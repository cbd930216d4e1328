#!/usr/bin/env bash
# Experiment (session 21): hand fitting with its temporal terms in the wrist frame (Eq. 14's
# joint acceleration and the warm start's smoothing; the default since this experiment, which
# ran it as `--fit-wrist-frame`) against the paper's world frame (`--fit-world-frame`); a report that exists is kept (the second run of session 21 re-made only
# runs/s21-accel/wrist, after the warm start joined the acceleration), on the default
# dataset's test split as remade in session 20: gears and JointInitNet alone, both fitted
# alike; first MAX clips (all 302 with MAX=0), mesh metrics on every 5th frame. Two evals side
# by side, one thread each.
#
#   tools/analysis/accel_wrist_frame_test.sh [MAX] [DATA] [OUT]
set -euo pipefail
cd "$(dirname "$0")/../.."
max=${1:-0}
data=${2:-runs/s20-default-test/data}
out=${3:-runs/s21-accel}
limit=()
[[ "$max" -gt 0 ]] && limit=(--max-sequences "$max")
run() {
  OMP_NUM_THREADS=1 build/apps/gears/gears eval --data "$data" --split test --baselines \
    --no-retrieval --no-truth --frame-step 5 --no-progress "${limit[@]}" "$@"
}
[[ -f "$out/world/report.md" ]] || run --fit-world-frame -o "$out/world" > "$out.world.log" 2>&1 &
[[ -f "$out/wrist/report.md" ]] || run -o "$out/wrist" > "$out.wrist.log" 2>&1 &
wait
grep -h "^| gears \|^| JointInitNet" "$out"/world/report.md "$out"/wrist/report.md | head -4
