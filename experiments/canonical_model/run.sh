#!/usr/bin/env bash
# Which committed denoiser should every notebook plan with? MCTD at the paper's budget (500 searches)
# on each candidate checkpoint, at the release's stop rule (the first goal-reaching simulation), DDIM
# eta 1 on seeds 0-9 and, on giant, eta 0 (the release's sampler) on seeds 0-2; 5 tasks per seed.
# One store per candidate (stores/); `table.py` summarises them into table.md.
#
# Run on 2026-12-17 at commit 1879f05, the last one where `cpu` still meant the transformer on giant
# and every candidate's checkpoint was tracked (the giant transformer, cpu_clean_context); a later
# tree maps `cpu` on giant to the chosen U-Net. To repeat it exactly:
#   git worktree add /tmp/mctd-1879f05 1879f05 && bash experiments/canonical_model/run.sh /tmp/mctd-1879f05 QUEUE
# QUEUE 0, 1 and 2 run side by side, one core each (queue 2 holds the giant U-Net's seeds 9-5, whose
# failing episodes run all 500 searches: up to 16 minutes each).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
tree=${1:?usage: run.sh TREE QUEUE}
queue=${2:?usage: run.sh TREE QUEUE}
sweep() {  # sweep PRESET TASK ETA STORE SEEDS...
  local preset=$1 task=$2 eta=$3 store=$4
  shift 4
  (cd "$tree" && python -m mctd sweep --preset "$preset" --tasks "$task" --methods mctd --seeds "$@" \
    --set mctd.eta="$eta" --set mctd.stop_on=simulation --store "$here/stores/$store.jsonl")
}
case "$queue" in
  0) sweep cpu pointmaze-medium 1.0 cpu 0 1 2 3 4 5 6 7 8 9
     sweep cpu pointmaze-large 1.0 cpu 0 1 2 3 4 5 6 7 8 9
     sweep cpu pointmaze-giant 1.0 cpu 0 1 2 3 4 5 6 7 8 9
     sweep cpu pointmaze-giant 0.0 cpu 0 1 2 ;;
  1) sweep cpu_unet_long pointmaze-medium 1.0 cpu_unet_long 0 1 2 3 4 5 6 7 8 9
     sweep cpu_unet_36k pointmaze-large 1.0 cpu_unet_36k 0 1 2 3 4 5 6 7 8 9
     sweep cpu_clean_context pointmaze-giant 1.0 cpu_clean_context 0 1 2 3 4 5 6 7 8 9
     sweep cpu_unet_low_lr_ema_snr100 pointmaze-giant 1.0 cpu_unet_low_lr_ema_snr100 0 1 2 3 4
     sweep cpu_unet_low_lr_ema_snr100 pointmaze-giant 0.0 cpu_unet_low_lr_ema_snr100 0 1 2 ;;
  2) sweep cpu_unet_low_lr_ema_snr100 pointmaze-giant 1.0 cpu_unet_low_lr_ema_snr100_b 9 8 7 6 5 ;;
  *) echo "QUEUE must be 0, 1 or 2, got '$queue'" >&2; exit 2 ;;
esac
