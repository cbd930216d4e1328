#!/usr/bin/env bash
# Experiment (session 23): Table 3's ablations re-trained with the current code, on the data of
# session 22's recipe run (RUN/data, made by scripts/train-default with the code of session 22,
# which is HEAD's data engine), so every row of the table comes from one recipe run and is
# measured with the current default fit (the fingers smoothed in the wrist frame). The full
# model of the table is that run's own (RUN/train, the recipe retrained in session 22), not the
# shipped one, which was trained on data HEAD no longer makes.
#
# Each ablation is configs/cpu-small.json with one switch changed (configs/ablations), trained
# two at a time side by side with one thread each, as GEARS_ABLATIONS=1 scripts/train-default
# does. Then two evals side by side, one thread each, on the same test split:
#   OUT/eval-a  the full model, r = 0 and w/o attention
#   OUT/eval-b  the full model, r = 20 and 30 mm
# Every step resumes after a kill (train --resume, eval's journal).
#
#   tools/analysis/table3_s23.sh [RUN] [OUT]     # defaults runs/s22, runs/s23-table3
set -euo pipefail
cd "$(dirname "$0")/../.."
gears=build/apps/gears/gears
run=${1:-runs/s22}
out=${2:-runs/s23-table3}
mkdir -p "$out"
[[ -f "$run/data/dataset.json" && -f "$run/train/best.ckpt" ]] || {
  echo "table3_s23: $run has no data/ or train/best.ckpt; run tools/analysis/remeasure_shipped.sh $run first" >&2
  exit 1
}
for pair in "no-local fc-mixer" "r-20mm r-30mm"; do
  pids=()
  for a in $pair; do
    grep -q "^15," "$out/$a/log.csv" 2>/dev/null && continue  # all 16 epochs trained
    resume=()
    [[ -f "$out/$a/state.pt" ]] && resume=(--resume)
    "$gears" -q train --config "configs/ablations/$a.json" --data "$run/data" -o "$out/$a" \
      --threads 1 "${resume[@]}" > "$out/$a.log" 2>&1 &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p"; done
done
ev() {
  OMP_NUM_THREADS=1 "$gears" eval --model "$run/train/best.ckpt" --data "$run/data" --split test \
    --no-truth --no-progress "$@"
}
[[ -f "$out/eval-a/report.md" ]] ||
  ev --ablations "$out/no-local" "$out/fc-mixer" -o "$out/eval-a" > "$out/eval-a.log" 2>&1 &
[[ -f "$out/eval-b/report.md" ]] ||
  ev --ablations "$out/r-20mm" "$out/r-30mm" -o "$out/eval-b" > "$out/eval-b.log" 2>&1 &
wait
grep -h "^| gears \|^| ablation\|^| r = \|^| w/o" "$out"/eval-a/report.md "$out"/eval-b/report.md
