#!/usr/bin/env bash
# Levers on Table 1's MCTD failures at our configuration (eta 1, the release's stop on the first
# goal-reaching simulation, 500 searches), one store per lever in stores/. Run from the repository root:
#   bash experiments/table1_levers/run.sh LEVER
set -euo pipefail
here=experiments/table1_levers
lever=${1:?usage: run.sh LEVER}
sweep() {  # sweep STORE TASKS... -- SETS...
  local store=$1; shift
  python -m mctd sweep --preset cpu --methods mctd --seeds 0 1 2 3 4 5 6 7 8 9 --set mctd.eta=1.0 \
    --set mctd.stop_on=simulation "$@" --store "$here/stores/$store.jsonl"
}
case "$lever" in
  # no goal-reaching plan (large's largest class): the giant maze's stronger guidance levels
  scales_set3) sweep scales_set3 --tasks pointmaze-large --set "mctd.guidance_scales=[0.5, 1, 2, 3, 4]" ;;
  # ... or twice the search budget
  budget1000) sweep budget1000 --tasks pointmaze-large --set mctd.max_search=1000 ;;
  # wall crossings (medium's and giant's largest class): replan every 50 steps from where the point is
  replanning_medium) python -m mctd sweep --preset cpu --methods mctd_replanning --seeds 0 1 2 3 4 5 6 7 8 9 \
      --set mctd_replanning.eta=1.0 --set mctd_replanning.stop_on=simulation --tasks pointmaze-medium \
      --store "$here/stores/replanning_medium.jsonl" ;;
  # ... and the evaluator's warp threshold at the point's top speed (5 steps x 0.2 x sqrt 2)
  warp_medium) sweep warp_medium --tasks pointmaze-medium --set mctd.warp_threshold=1.414 ;;
  # the tree is exhausted: 10 tokens -> 60 schedule rows / 20 per expansion = depth 3, at most
  # 5 + 25 + 125 = 155 nodes, so 500 searches never bind; 12 rows per expansion = depth 5 (the
  # release's depth, S = 5 subplans: 3905 nodes)
  depth5_large) sweep depth5_large --tasks pointmaze-large --set mctd.partial_denoising_steps=12 ;;
  depth5_medium) sweep depth5_medium --tasks pointmaze-medium --set mctd.partial_denoising_steps=12 ;;
  # at S = 5 large's task 2 still fails, every time after all 500 searches: twice the budget there
  s5_budget1000_t2) sweep s5_budget1000_t2 --tasks pointmaze-large --task-ids 2 --set mctd.subplans=5 --set mctd.max_search=1000 ;;
  # Fast-MCTD's breadth beat sequential UCT on large: a larger exploration weight W at S = 5, seeds
  # 0-4 and 5-9 side by side (uct_a, uct_b)
  uct_a) python -m mctd sweep --preset cpu --methods mctd --seeds 0 1 2 3 4 --set mctd.eta=1.0 --set mctd.stop_on=simulation \
      --tasks pointmaze-large --set mctd.subplans=5 --set mctd.uct_weight=5 --store "$here/stores/uct5_large.jsonl" ;;
  uct_b) python -m mctd sweep --preset cpu --methods mctd --seeds 5 6 7 8 9 --set mctd.eta=1.0 --set mctd.stop_on=simulation \
      --tasks pointmaze-large --set mctd.subplans=5 --set mctd.uct_weight=5 --store "$here/stores/uct5_large_b.jsonl" ;;
  # medium's wall crossings are tasks 3 and 4: cheap probes on those two only, at S = 5
  m34) for probe in "jumpy1 mctd.jumpy_interval=1" "terminal mctd.stop_on=terminal" \
                    "set1 mctd.guidance_scales=[0,0.02,0.05,0.07,0.1]" "warp mctd.warp_threshold=1.414"; do
         set -- $probe
         sweep "m34_$1" --tasks pointmaze-medium --task-ids 3 4 --set mctd.subplans=5 --set "$2"
       done ;;
  *) echo "unknown LEVER '$lever' (valid: scales_set3, budget1000, replanning_medium, warp_medium, depth5_large, depth5_medium, m34, s5_budget1000_t2, uct_a, uct_b)" >&2; exit 2 ;;
esac
