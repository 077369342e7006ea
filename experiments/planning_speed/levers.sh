#!/usr/bin/env bash
# Levers on Table 1's Fast-MCTD (tuned) with a candidate giant model, against its largest failure
# class (wall crossings: failures.py). Each lever changes one setting of the column; 10 seeds.
# Usage: bash experiments/planning_speed/levers.sh PRESET LEVER...   (LEVER: key=value, e.g. jumpy_interval=5)
set -euo pipefail
cd "$(dirname "$0")/../.."
preset=${1:?usage: levers.sh PRESET LEVER...}
shift
for lever in "$@"; do
  echo "== $preset $lever"
  python -m mctd sweep --preset "$preset" --tasks pointmaze-giant --methods parallel_mctd --seeds 0 1 2 3 4 5 6 7 8 9 \
    --set parallel_mctd.stop_on=simulation --set parallel_mctd.subplans=5 --set parallel_mctd.eta=1.0 \
    --set parallel_mctd.gradient_every=10 --set "parallel_mctd.$lever" \
    --checkpoints runs/candidates --store "experiments/planning_speed/stores/levers_${preset}_giant.jsonl"
done
