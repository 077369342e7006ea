#!/usr/bin/env bash
# Issue 40: the candidate planning models at Table 1's three MCTD columns, 10 seeds. The canonical
# models' cells are Table 1's own episodes (figures/01_maze/episodes.jsonl); this runs the others.
# Restores the giant candidates' checkpoints (untracked since 1c44156 / 98dcb86) from git history into
# runs/candidates/, then runs QUEUE (0 or 1: one core each, side by side). `summary.py` tabulates.
set -euo pipefail
cd "$(dirname "$0")/../.."
queue=${1:?usage: run.sh QUEUE}
restore() {  # restore COMMIT PATH_AT_COMMIT PRESET
  local d=runs/candidates/$3/pointmaze-giant
  [[ -f $d/model.safetensors ]] && return 0
  mkdir -p "$d"
  for f in config.json model.safetensors train_log.jsonl; do git show "$1:$2/$f" > "$d/$f"; done
}
restore 1879f05 checkpoints/cpu/pointmaze-giant cpu_transformer
restore 1879f05 checkpoints/cpu_clean_context/pointmaze-giant cpu_clean_context
[[ -e runs/candidates/cpu_unet_36k ]] || ln -s ../../checkpoints/cpu_unet_36k runs/candidates/
run() {  # run PRESET MAZE: the cheapest column first, so a stopped queue has whole seeds of those
  for column in "Fast-MCTD (tuned)" "MCTD (tuned)" MCTD; do
    python experiments/planning_speed/run.py "$1" "$2" --columns "$column"
  done
}
case "$queue" in
  0) run cpu_transformer giant ;;
  1) run cpu_clean_context giant; run cpu_unet_36k large ;;
  *) echo "QUEUE must be 0 or 1, got '$queue'" >&2; exit 2 ;;
esac
