"""Why do episodes fail although the planner found a plan? Re-run episodes (same seeds as the
sweeps, so the same plans) and check each first plan against the walls, which planners never see.

    python experiments/scripts/probe_plan_feasibility.py --preset cpu_unet --task pointmaze-medium --method mctd \
        --seeds 0 1 --task-ids 1 2 3 4 5 --json experiments/other_denoisers/table1_cpu_unet/plan_feasibility.json

Prints, per episode, success and whether the first plan warps or crosses a wall; then the share of
failures and successes whose plan crossed a wall.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from mctd.eval.episodes import run_episode
from mctd.eval.cells import load_model_and_task
from mctd.io import write_json
from mctd.planners.registry import build_planner


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", required=True)
    ap.add_argument("--task", required=True)
    ap.add_argument("--method", default="mctd")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--task-ids", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--json", help="write the per-episode records here")
    args = ap.parse_args()
    torch.set_num_threads(1)  # as the sweeps: two threads beside another job oversubscribe the cores
    model, task = load_model_and_task(args.preset, args.task)
    planner, horizon, params = build_planner(args.method, model, task)
    env, records = task.make_env(), []
    for seed in args.seeds:
        for task_id in args.task_ids:
            r = run_episode(task, planner, task_id, seed, horizon, env=env, keep_trajectory=True)
            first = r["plans"][0]
            points = np.concatenate([first["start"][None, :2], first["plan"][:, :2]], axis=0)
            rec = dict(seed=seed, task_id=task_id, success=r["success"], searches=r["searches"],
                       plan_warps=task.warps(first["plan"], first["start"]),
                       plan_crosses_wall=bool(task.geometry.path_crosses_wall(points)))
            records.append(rec)
            print(rec, flush=True)
    env.close()
    for outcome, name in ((0.0, "failures"), (1.0, "successes")):
        group = [r for r in records if r["success"] == outcome]
        if group:
            walls = sum(r["plan_crosses_wall"] for r in group)
            print(f"{name}: {len(group)}, first plan crosses a wall in {walls} ({100 * walls / len(group):.0f} %)")
    if args.json:
        write_json(Path(args.json), dict(args=vars(args), params=params, episodes=records))


if __name__ == "__main__":
    main()
