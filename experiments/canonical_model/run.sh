#!/usr/bin/env bash
# Which committed denoiser should every notebook plan with? MCTD at the paper's budget (500
# searches) on each candidate checkpoint, at the release's stop rule (first goal-reaching
# simulation), DDIM eta 1 on seeds 0-9 and eta 0 on seeds 0-4, 5 tasks each. One store per
# candidate; `table.py` summarises them into table.md.
# Usage: bash experiments/canonical_model/run.sh QUEUE   (QUEUE 0 or 1: run both at once, one core each)
set -euo pipefail
cd "$(dirname "$0")/../.."
here=experiments/canonical_model
queue0=("pointmaze-medium cpu" "pointmaze-medium cpu_unet_long" "pointmaze-large cpu" "pointmaze-giant cpu")
queue1=("pointmaze-large cpu_unet_36k" "pointmaze-giant cpu_clean_context" "pointmaze-giant cpu_unet_low_lr_ema_snr100")
case "${1:-}" in 0) jobs=("${queue0[@]}");; 1) jobs=("${queue1[@]}");; *) echo "usage: $0 0|1" >&2; exit 2;; esac
for eta_seeds in "1.0:0 1 2 3 4 5 6 7 8 9" "0.0:0 1 2 3 4"; do
  eta=${eta_seeds%%:*}; seeds=${eta_seeds#*:}
  for job in "${jobs[@]}"; do
    set -- $job
    # shellcheck disable=SC2086
    python -m mctd sweep --preset "$2" --tasks "$1" --methods mctd --seeds $seeds \
      --set mctd.eta=$eta --set mctd.stop_on=simulation --store "$here/stores/$2.jsonl"
  done
done
