"""04's MCTD arm at Table 1's configuration (the planners' default) on the canonical large and giant
models, budgets 10-500 searches, seeds in order, into figures/04_scaling/episodes.jsonl (resumable):
    python experiments/planning_speed/scaling_mctd.py MAZE SEED...
"""
import sys
from pathlib import Path

from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import run_sweep
from mctd.sections.scaling import budget_variants

ROOT = Path(__file__).resolve().parents[2]
maze, seeds = sys.argv[1], [int(s) for s in sys.argv[2:]]
variants = [v for v in budget_variants({"MCTD": [10, 25, 50, 100, 200, 500]}) if v[1] == "mctd"]
store = EpisodeStore(ROOT / "figures" / "04_scaling" / "episodes.jsonl")
for seed in seeds:
    run_sweep(store, "cpu", [f"pointmaze-{maze}"], [], [1, 2, 3, 4, 5], [seed], variants=variants, progress=False)
    print(f"{maze} seed {seed} done", flush=True)
