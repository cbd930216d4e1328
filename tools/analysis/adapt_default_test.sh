#!/usr/bin/env bash
# Experiment (session 20, issue 6): the shipped model adapted to each object of the default
# dataset's test split (`gears adapt`), evaluated beside the shipped model itself.
#
#   1. make-data --splits test: the default dataset's test objects alone (scripts/train-default's
#      recipe: 192 objects, 8 grasps each, seed 2024), the clips a full run would make of them
#   2. gears adapt of each test object's mesh (its grasps are gears' own, seed 2, none of the
#      test clips): 120 grasps, one reach each, right hands only (a left clip is its right clip
#      mirrored, and training mirrors it back), 6 epochs from 1.5e-4
#   3. gears eval --baselines --adapted: gears, JointInitNet alone, relaxed hand and
#      "gears, adapted" on the same clips (no retrieval: the training split is not made)
#
#   tools/analysis/adapt_default_test.sh [OUT] [JOBS]      (JOBS objects at a time, 1 thread each)
#
# GRASPS (120) and EPOCHS (6) in the environment change step 2; DATA=DIR takes the test split
# made by an earlier run as it is, without make-data (session 21: GRASPS=240 EPOCHS=8
# DATA=runs/s20-default-test/data into runs/s21-adapt240).
set -euo pipefail
cd "$(dirname "$0")/../.."
run=${1:-runs/s20-default-test}
jobs=${2:-2}
gears=build/apps/gears/gears
grasps=${GRASPS:-120}
epochs=${EPOCHS:-6}
data=${DATA:-$run/data}
mkdir -p "$run/adapted"

if [[ -z "${DATA:-}" ]]; then
  resume=()
  [[ -f "$data/dataset.json" ]] && resume=(--resume)
  "$gears" make-data -o "$data" --objects 192 --grasps-per-object 8 --seed 2024 --splits test \
    "${resume[@]}"
fi

adapt_one() {
  local name=$1
  [[ -f "$run/adapted/$name.ckpt" ]] && return 0
  "$gears" adapt "$data/objects/$name.obj" -o "$run/adapted/$name.ckpt" --grasps "$grasps" \
    --sequences-per-grasp 1 --no-left --epochs "$epochs" --threads 1 >"$run/adapted/$name.log" 2>&1
  echo "adapted $name: $(tail -2 "$run/adapted/$name.log" | head -1)"
}
export -f adapt_one
export run gears data grasps epochs
/usr/bin/python3 -c "import json,sys; print('\n'.join(json.load(open(sys.argv[1]))['splits']['test']))" \
  "$data/dataset.json" | xargs -P "$jobs" -I{} bash -c 'adapt_one {}'

"$gears" eval --data "$data" --split test --baselines --no-retrieval --frame-step 5 \
  --adapted "$run/adapted" --no-progress -o "$run/eval"
echo "adapt_default_test: report at $run/eval/report.md"
