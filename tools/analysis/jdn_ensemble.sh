#!/usr/bin/env bash
# Experiment (session 22): does a second displacement stage help the shipped one? The shipped
# model's JointInitNet, and on its joints the refined joints of two displacement stages mixed,
# w * shipped + (1 - w) * second, where the second is the recipe retrained in session 22
# (runs/s22/train/best.ckpt, trained on other grasps of the same objects and on its own
# JointInitNet's errors). w = 0.5 (the two averaged) and w = 0 (the second alone, on joints it
# was not trained on). The experiment's code is tools/analysis/jdn_ensemble.patch (two
# environment variables read by synth's pipeline), applied in a git worktree at WORKTREE of
# commit a13c6d7, the code it was written against and run on, and built there; main is left as
# it is. On RUN's test split: gears and JointInitNet alone
# (which the mix does not touch), mesh metrics on every 5th frame, two evals side by side.
#
#   tools/analysis/jdn_ensemble.sh [RUN] [WORKTREE]    # default runs/s22, /work/exp
set -euo pipefail
cd "$(dirname "$0")/../.."
main=$(pwd)
run=$(realpath "${1:-runs/s22}")
tree=${2:-/work/exp}
patch="$main/tools/analysis/jdn_ensemble.patch"
[[ -d "$tree" ]] || git worktree add "$tree" a13c6d7
(
  cd "$tree"
  # Applied once; a tree it neither applies to nor is applied in stops the experiment, which
  # would otherwise measure the shipped model alone under the mixed rows' names.
  if ! git apply --reverse --check "$patch" 2>/dev/null; then
    git apply "$patch"
  fi
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  CCACHE_BASEDIR="$tree" cmake --build build -j "$(nproc)" --target gears_main gears >/dev/null
)
ev() {
  local w=$1
  GEARS_EXPERIMENT_SECOND_REFINER="$run/train/best.ckpt" GEARS_EXPERIMENT_REFINER_WEIGHT="$w" \
    OMP_NUM_THREADS=1 "$tree/build/apps/gears/gears" eval \
    --model "$main/assets/models/gears-cpu-small.ckpt" --data "$run/data" --split test \
    --baselines --no-retrieval --no-truth --frame-step 5 --no-progress -o "$run/ensemble-w$w"
}
for w in 0.5 0; do
  [[ -f "$run/ensemble-w$w/report.md" ]] || ev "$w" > "$run/ensemble-w$w.log" 2>&1 &
done
wait
grep -h "^| gears \|^| JointInitNet" "$run"/ensemble-w0.5/report.md "$run"/ensemble-w0/report.md
