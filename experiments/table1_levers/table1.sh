#!/usr/bin/env bash
# Table 1's new columns (mctd.sections.maze.MAZE_TABLES) run outside the notebook, two queues side by
# side (one core each), each into its own store; `merge` adds their episodes to the notebook's store
# (figures/01_maze/episodes.jsonl; identical parameters = identical keys), after which
#   papermill notebooks/01_maze.ipynb figures/01_maze.ipynb -p publish true
# tabulates them. Run from the repository root: bash experiments/table1_levers/table1.sh QUEUE|merge
set -euo pipefail
here=experiments/table1_levers
seeds="0 1 2 3 4 5 6 7 8 9"
sweep() {  # sweep STORE METHOD TASKS -- SETS...
  local store=$1 method=$2 tasks=$3; shift 3
  python -m mctd sweep --preset cpu --methods "$method" --tasks $tasks --seeds $seeds "$@" --store "$here/stores/$store.jsonl"
}
case "${1:?usage: table1.sh A|B|merge}" in
  # MCTD, the paper's configuration (giant: the canonical-model experiment's eta-0 episodes + runs/t26)
  A) sweep release mctd "pointmaze-medium pointmaze-large" --set mctd.stop_on=simulation --set mctd.subplans=5
     # Fast-MCTD (tuned); as run on 2026-12-17 this command ran as its own process, and giant's seeds
     # 9-5 a second one beside it (the same command with --tasks pointmaze-giant --seeds 9 8 7 6 5
     # --store $here/stores/fast_mctd_giant_b.jsonl)
     sweep fast_mctd parallel_mctd "pointmaze-medium pointmaze-large pointmaze-giant" --set parallel_mctd.stop_on=simulation \
       --set parallel_mctd.subplans=5 --set parallel_mctd.eta=1.0 --set parallel_mctd.gradient_every=10 ;;
  # Diffusion Forcing (tuned): medium and large 10 seeds, giant (3 min per episode here) seed 0
  B) sweep df_tuned diffusion_forcing "pointmaze-medium pointmaze-large" --set diffusion_forcing.eta=1.0
     seeds=0 sweep df_tuned_giant diffusion_forcing pointmaze-giant --set diffusion_forcing.eta=1.0 ;;
  merge) python - <<'PY'
from pathlib import Path
from mctd.notebook import seed_store

target = Path("figures/01_maze/episodes.jsonl")
lever = Path("experiments/table1_levers/stores")
# the queues' stores, the S = 5 lever runs (MCTD tuned on medium and large), giant's MCTD at the
# release's stop: eta 0 seeds 3-9 (release_giant, run with `python -m mctd sweep --preset cpu --tasks
# pointmaze-giant --methods mctd --seeds 3 4 5 6 7 8 9 --set mctd.stop_on=simulation`), eta 0 seeds
# 0-2 and eta 1 seeds 0-9 from the canonical-model experiment (S = 5 is the giant U-Net's own depth)
sources = [lever / f"{s}.jsonl" for s in ("release", "release_giant", "fast_mctd", "fast_mctd_giant_b", "df_tuned", "df_tuned_giant",
                                          "depth5_medium", "depth5_large")]
sources += sorted(Path("experiments/canonical_model/stores").glob("cpu_unet_low_lr_ema_snr100*.jsonl"))
for source in sources:
    print(f"{source} -> {target}: {seed_store(source, target)} episodes added")
PY
  ;;
  *) echo "QUEUE must be A, B or merge, got '$1'" >&2; exit 2 ;;
esac
