#!/usr/bin/env bash
# Experiment (session 21): synthesis with the grasp held (`--hold-grasp`) on the default
# dataset's test split as remade in session 20 (tools/analysis/adapt_default_test.sh), beside
# the same eval without it (runs/s21-adapt240/eval): gears, JointInitNet alone and the relaxed
# hand, mesh metrics on every 5th frame.
#
#   tools/analysis/hold_grasp_test.sh [DATA] [OUT]
set -euo pipefail
cd "$(dirname "$0")/../.."
data=${1:-runs/s20-default-test/data}
out=${2:-runs/s21-hold-grasp/eval}
build/apps/gears/gears eval --data "$data" --split test --baselines --no-retrieval \
  --frame-step 5 --hold-grasp --no-progress -o "$out"
