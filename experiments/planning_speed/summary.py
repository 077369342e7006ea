"""Tabulate issue 40's candidate measurement and apply its choice rule; writes table.md beside it.

Per (maze, candidate model, Table 1 MCTD column): success % (mean ± population std over seeds, n
seeds, 5 tasks each), the median / mean planning seconds and median NFE per episode. The canonical
models' cells are Table 1's own episodes (figures/01_maze/episodes.jsonl), the others this folder's
stores. Timings of different stores ran on different days and loads: compare models by the median
NFE, and by seconds only as measured side by side (scripts/bench_speed.py).

The rule (issue 40, as it reads): among the candidates whose success at Table 1's configuration
(its MCTD column, the paper's MCTD) is within seed noise of the best (the best mean minus the larger
of the two seed stds; 10 seeds), the one with the lowest median planning time in that column wins.
The tuned columns are shown beside it: a model the rule picks should not lose them outside noise.

    python experiments/planning_speed/summary.py
"""
from __future__ import annotations

import statistics
from collections import defaultdict
from pathlib import Path

from functools import lru_cache

import numpy as np

from mctd.checkpoints import has_checkpoint
from mctd.eval.store import EpisodeStore
from mctd.eval.keys import setting_hash
from mctd.eval.cells import episode_setting, guidance_setting, load_model_and_task
from mctd.eval.sweep import seed_success
from mctd.planners.registry import build_planner
from mctd.sections.maze import table_columns

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
COLUMNS = {label: (method, params) for label, method, params in table_columns("table1_pointmaze")
           if label in ("MCTD", "MCTD (tuned)", "Fast-MCTD (tuned)")}


@lru_cache(maxsize=None)
def column_hashes(preset: str, task: str) -> dict[str, str]:
    """Stored parameter hash -> Table 1 column, for `preset`'s checkpoint on `task` (as the sweep keys them)."""
    root = None if has_checkpoint(preset, task) else ROOT / "runs" / "candidates"
    model, task_obj = load_model_and_task(preset, task, root)
    out = {}
    for label, (method, params) in COLUMNS.items():
        _, _, resolved = build_planner(method, model, task_obj, params)
        out[setting_hash(task, method, episode_setting(resolved, preset, model, guidance_setting(task_obj)))] = label
    return out


def cells() -> dict:
    stores = [ROOT / "figures/01_maze/episodes.jsonl", *sorted((HERE / "stores").glob("*.jsonl"))]
    groups = defaultdict(list)
    for path in stores:
        for rec in EpisodeStore(path).records.values():
            if rec["task"] not in ("pointmaze-large", "pointmaze-giant") or "mctd" not in rec["method"]:
                continue
            label = column_hashes(rec["params"]["preset"], rec["task"]).get(rec["param_hash"])
            if label:
                groups[(rec["task"], rec["params"]["preset"], rec["params"]["checkpoint_step"], label)].append(rec)
    out = {}
    for key, recs in groups.items():
        seeds = seed_success(recs, [1, 2, 3, 4, 5])
        if seeds:
            tasks_of = defaultdict(set)
            for r in recs:
                tasks_of[r["seed"]].add(r["task_id"])
            whole = [r for r in recs if len(tasks_of[r["seed"]]) == 5]  # the seeds the success counts
            out[key] = dict(mean=100 * np.mean(seeds), std=100 * np.std(seeds), n=len(seeds),
                            median_s=statistics.median(r["planning_seconds"] for r in whole),
                            mean_s=float(np.mean([r["planning_seconds"] for r in whole])),
                            median_nfe=statistics.median(r["nfe"] for r in whole), episodes=len(whole))
    return out


def near_best(table: dict) -> dict:
    """(maze, model, column) -> True where the cell (10 seeds) is within seed noise of the column's best."""
    out = {}
    for maze, label in {(k[0], k[3]) for k in table}:
        cands = {k: v for k, v in table.items() if k[0] == maze and k[3] == label and v["n"] >= 10}
        if cands:
            best = max(cands.values(), key=lambda v: v["mean"])
            for k, v in cands.items():
                out[k] = best["mean"] - v["mean"] <= max(best["std"], v["std"])
    return out


def verdicts(table: dict, near: dict) -> list[str]:
    lines = []
    for maze in sorted({k[0] for k in table}):
        models = sorted({k[1:3] for k in table if k[0] == maze})
        eligible = [m for m in models if near.get((maze, *m, "MCTD"), False)]
        cost = {m: table[(maze, *m, "MCTD")]["median_s"] for m in eligible}
        won = min(eligible, key=cost.get) if eligible else None
        lines.append(f"- {maze.split('-')[1]}: within noise at Table 1's MCTD: "
                     f"{', '.join(f'{p} ({s}, median {cost[(p, s)]:.2f} s)' for p, s in eligible) or 'none'}; "
                     f"the rule picks {f'{won[0]} ({won[1]})' if won else 'nothing yet'}")
    return lines


def main() -> None:
    table = cells()
    near = near_best(table)
    lines = ["| maze | model (step) | column | success % | n | median s | mean s | median NFE | within noise of best |",
             "|---|---|---|---|---|---|---|---|---|"]
    for key in sorted(table, key=lambda k: (k[0], list(COLUMNS).index(k[3]), k[1])):
        v, (maze, preset, step, label) = table[key], key
        mark = {True: "yes", False: "no"}.get(near.get(key), "n < 10")
        lines.append(f"| {maze.split('-')[1]} | {preset} ({step}) | {label} | {v['mean']:.0f} ± {v['std']:.0f} | "
                     f"{v['n']} | {v['median_s']:.2f} | {v['mean_s']:.1f} | {v['median_nfe']:.0f} | {mark} |")
    text = "\n".join(lines + [""] + verdicts(table, near)) + "\n"
    (HERE / "table.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
