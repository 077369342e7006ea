#!/usr/bin/env bash
# Issue 42: the paper's own Diffuser on one maze, end to end, resumable at every stage:
#   1. train diffuser_paper to its 20k steps (resumes runs/models/diffuser_paper/pointmaze-MAZE);
#   2. ship it: config, weights and log (not the optimiser state) to checkpoints/diffuser_paper/,
#      converted to float16 (the weights the episodes are keyed by, so before any episode);
#   3. Table 1's Diffuser columns with it, 10 seeds, into this maze's own store
#      (experiments/diffuser_paper/stores/MAZE.jsonl; two processes never append to one store);
#      Random Search last (its cost: 40 samples a plan).
# `merge` adds both stores to notebook 01's (figures/01_maze/paper_diffuser/episodes.jsonl), after
# which `papermill --cwd notebooks notebooks/01_maze.ipynb figures/01_maze.ipynb -p publish true`
# tabulates them. Run from the repository root, one maze per core:
#   bash experiments/diffuser_paper/table1.sh medium   and   bash experiments/diffuser_paper/table1.sh large
set -euo pipefail
here=experiments/diffuser_paper
maze=${1:?usage: table1.sh medium|large|merge}
if [[ $maze == merge ]]; then
  python - <<'PY'
from pathlib import Path
from mctd.notebook import seed_store
for maze in ("medium", "large"):
    n = seed_store(Path(f"experiments/diffuser_paper/stores/{maze}.jsonl"), Path("figures/01_maze/paper_diffuser/episodes.jsonl"))
    print(f"{maze}: {n} episodes added")
PY
  exit 0
fi
[[ $maze == medium || $maze == large ]] || { echo "maze must be medium or large, got '$maze'" >&2; exit 2; }
task=pointmaze-$maze run=runs/models/diffuser_paper/$task ship=checkpoints/diffuser_paper/$task
if pgrep -f -- "--out $run( |$)" > /dev/null; then  # one trainer per run folder
  echo "a training of $run is already running: stop it first (it resumes here)" >&2; exit 1
fi
python -m mctd train --preset diffuser_paper --task "$task" --out "$run" --init-root runs/models \
  --set train.checkpoint_every=250
if [[ ! -f $ship/model.safetensors ]]; then
  tmp=$ship.tmp
  rm -rf "$tmp"
  mkdir -p "$tmp"
  cp "$run"/{config.json,model.safetensors,train_log.jsonl} "$tmp"/
  python -m mctd convert "$tmp" --dtype float16
  rm -rf "$ship"  # a partial copy without weights
  mv "$tmp" "$ship"
fi
for method in diffuser diffuser_replanning diffuser_random_search; do
  python -m mctd sweep --preset paper --methods "$method" --tasks "$task" --seeds 0 1 2 3 4 5 6 7 8 9 \
    --store "$here/stores/$maze.jsonl"
done
