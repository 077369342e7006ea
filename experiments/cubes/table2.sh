#!/usr/bin/env bash
# Table 2's columns (mctd.sections.cubes.CUBE_TABLES) run outside the notebook: two queues side by
# side (one core each), each into its own store; `merge` adds their episodes to the notebook's store
# (figures/02_cubes/episodes.jsonl; identical parameters = identical keys), after which
#   papermill notebooks/02_cubes.ipynb figures/02_cubes.ipynb -p publish true
# tabulates them. Run from the repository root with the models under checkpoints/:
#   CUBES="cube-single" bash experiments/cubes/table2.sh A|B|merge
set -euo pipefail
here=experiments/cubes
seeds=${SEEDS:-"0 1 2 3 4 5 6 7 8 9"}
tasks=${CUBES:-cube-single}
sweep() {  # sweep STORE METHOD -- SETS...
  local store=$1 method=$2; shift 2
  python -m mctd sweep --preset cpu --methods "$method" --tasks $tasks --seeds $seeds "$@" --store "$here/stores/$store.jsonl"
}
release="stop_on=simulation subplans=5"   # mctd.sections.cubes.CUBE_MCTD
sets() { for kv in $release; do echo "--set $1.$kv"; done; }
case "${1:?usage: table2.sh A|B|merge}" in
  A) sweep diffusion_forcing diffusion_forcing
     sweep mctd mctd $(sets mctd) --set mctd.hold_others=false --set mctd.legal_moves=false ;;   # as CUBE_TABLES' MCTD column
  B) sweep mctd_replanning mctd_replanning $(sets mctd_replanning)
     sweep diffuser diffuser
     sweep diffuser_replanning diffuser_replanning ;;
  single_performer)  # the parenthetical column on multi-cube tasks (on cube-single it is MCTD-Replanning itself)
     sweep mctd_replanning_single mctd_replanning $(sets mctd_replanning) --set mctd_replanning.performer=single ;;
  merge) python - <<'PY'
from pathlib import Path
from mctd.notebook import seed_store

target = Path("figures/02_cubes/episodes.jsonl")
for source in sorted(Path("experiments/cubes/stores").glob("*.jsonl")):
    # levers tried and the data-size runs (README): their models differ from the committed ones
    # while their keys (checkpoint steps, not data) may not, so they never join Table 2's store
    if source.name.startswith(("lever_", "datasize_")):
        continue
    print(f"{source} -> {target}: {seed_store(source, target)} episodes added")
PY
  ;;
  *) echo "QUEUE must be A, B, single_performer or merge, got '$1'" >&2; exit 2 ;;
esac
