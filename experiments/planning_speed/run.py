"""Issue 40's candidate measurement: Table 1's three MCTD columns (MCTD, MCTD (tuned), Fast-MCTD
(tuned), with exactly the settings `mctd.sections.maze.MAZE_TABLES` gives them) on one candidate
planning model of one maze, seeds in order, into stores/<preset>_<maze>.jsonl (resumable).

    python experiments/planning_speed/run.py PRESET MAZE [--columns LABEL ...] [--seeds ...]

Candidates' checkpoints live under runs/candidates/<preset>/<task>/ (restored from git history by
run.sh; the committed U-Net is linked there), so every candidate is loaded the same way.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import run_sweep
from mctd.sections.maze import table_columns

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
MCTD_COLUMNS = ("MCTD", "MCTD (tuned)", "Fast-MCTD (tuned)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("preset")
    p.add_argument("maze", choices=("medium", "large", "giant"))
    p.add_argument("--columns", nargs="+", default=list(MCTD_COLUMNS), choices=MCTD_COLUMNS)
    p.add_argument("--seeds", nargs="+", type=int, default=list(range(10)))
    a = p.parse_args()
    columns = [c for c in table_columns("table1_pointmaze") if c[0] in a.columns]
    store = EpisodeStore(HERE / "stores" / f"{a.preset}_{a.maze}.jsonl")
    for seed in a.seeds:  # seed-major across the columns: a stopped queue leaves whole seeds of each
        run_sweep(store, a.preset, [f"pointmaze-{a.maze}"], [], [1, 2, 3, 4, 5], [seed],
                  checkpoints_root=ROOT / "runs" / "candidates", variants=columns, progress=False)
        print(f"seed {seed} done", flush=True)


if __name__ == "__main__":
    main()
