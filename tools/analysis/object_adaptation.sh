#!/usr/bin/env bash
# Experiment (session 20, issue 6): does the displacement stage, fine-tuned on grasps that gears
# synthesises itself on a new object's mesh, refine better on that object?
#
# The test clips' objects are new to the shipped model. For each object:
#   test grasps   gears grasp --count 8  --seed 1  → make-data → the clips the models are scored on
#   adapt grasps  gears grasp --count 40 --seed 2  → make-data → clips to fine-tune on
#   shipped       gears eval of the shipped model on the test clips (with JointInitNet alone,
#                 the relaxed hand, and retrieval from the adapt clips: a lookup of the same
#                 generator's grasps of this object, the control for "it only memorises them")
#   adapted       train --init-from shipped --freeze-init on the adapt clips
#                 (configs/variants/adapt-object.json: 6 epochs from 1.5e-4), then gears eval
# No test clip is seen by any model: the adapt grasps are other draws of the same generator on
# the same mesh, which is all a user with a new object has.
#
#   tools/analysis/object_adaptation.sh OUT [JOBS]     (JOBS objects at a time, 1 thread each)
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:?usage: object_adaptation.sh OUT [JOBS]}
jobs=${2:-2}
gears=build/apps/gears/gears
model=assets/models/gears-cpu-small.ckpt
mkdir -p "$out"

# name  source (kind:size:object-seed, or a mesh file)
objects=(
  "box-a box:0.14:9001" "sphere-a sphere:0.08:9002" "cylinder-a cylinder:0.16:9003"
  "capsule-a capsule:0.12:9004" "ellipsoid-a ellipsoid:0.13:9005" "torus-a torus:0.12:9006"
  "cone-a cone:0.14:9007" "superquadric-a superquadric:0.12:9008" "mug-a mug:0.12:9009"
  "bottle-a bottle:0.2:9010" "hammer-a hammer:0.25:9011" "pan-a pan:0.25:9012"
  "ycb-mustard ../shared/data/ycb/006_mustard_bottle/textured.obj"
  "ycb-mug ../shared/data/ycb/025_mug/textured.obj"
  "ycb-drill ../shared/data/ycb/035_power_drill/textured.obj"
)

one_object() {
  local name=$1 source=$2 dir="$out/$1"
  mkdir -p "$dir"
  local what=()
  if [[ "$source" == *:* ]]; then
    IFS=: read -r kind size oseed <<<"$source"
    what=(--kind "$kind" --size "$size" --object-seed "$oseed")
  else
    what=("$source")
  fi
  local t0=$SECONDS
  [[ -f "$dir/test.npz" ]] || "$gears" grasp "${what[@]}" --count 8 --seed 1 --betas-std 1 \
    --threads 1 -o "$dir/test.npz" >"$dir/grasp-test.log" 2>&1
  [[ -f "$dir/adapt.npz" ]] || "$gears" grasp "${what[@]}" --count 40 --seed 2 --betas-std 1 \
    --threads 1 -o "$dir/adapt.npz" >"$dir/grasp-adapt.log" 2>&1
  local t_grasps=$((SECONDS - t0))
  for set in test adapt; do
    [[ -f "$dir/$set-data/dataset.json" ]] || "$gears" make-data -o "$dir/$set-data" \
      --static-grasps "$dir/$set.npz" --sequences-per-grasp 2 --seed 16 \
      >"$dir/make-$set.log" 2>&1
  done
  local t_data=$((SECONDS - t0))
  [[ -f "$dir/eval-shipped/report.json" ]] || "$gears" eval --model "$model" \
    --data "$dir/test-data" --split all --baselines --retrieval-data "$dir/adapt-data" \
    --retrieval-frame-step 1 --frame-step 5 --no-progress -o "$dir/eval-shipped" \
    >"$dir/eval-shipped.log" 2>&1
  local t1=$SECONDS
  [[ -f "$dir/run/last.ckpt" ]] || OMP_NUM_THREADS=1 "$gears" train \
    --config configs/variants/adapt-object.json --data "$dir/adapt-data" -o "$dir/run" \
    --init-from "$model" --freeze-init --threads 1 >"$dir/train.log" 2>&1
  local t_train=$((SECONDS - t1))
  [[ -f "$dir/eval-adapted/report.json" ]] || "$gears" eval --model "$dir/run/last.ckpt" \
    --data "$dir/test-data" --split all --no-truth --no-retrieval --frame-step 5 --no-progress \
    -o "$dir/eval-adapted" >"$dir/eval-adapted.log" 2>&1
  echo "$name grasps ${t_grasps}s data ${t_data}s train ${t_train}s" >>"$out/times.txt"
  echo "done $name"
}
export -f one_object
export out gears model

printf '%s\n' "${objects[@]}" | xargs -P "$jobs" -L 1 bash -c 'one_object "$0" "$1"'
echo "object_adaptation: reports under $out/*/eval-{shipped,adapted}"
