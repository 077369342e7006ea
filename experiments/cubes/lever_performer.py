"""Lever: one `CubePerformer` setting (or, prefixed `task.`, one `Cubes` setting) changed,
MCTD-Replanning (the sweep's column, same episodes).

    python experiments/cubes/lever_performer.py carry_slides=1.0 single 0,3,5,6 4,1,5,2
    python experiments/cubes/lever_performer.py task.slide_step=0.3 single 0,1,2,3,4,5,6,7,8,9

Arguments: SETTING=VALUE, the cube count, seeds, and optionally task ids (default all five; with as
many ids as seeds, the pairs (task, seed) only). Prints each episode (task, seed, success, steps) and
the mean.
"""
import sys

import numpy as np
import torch

from mctd.eval.episodes import run_episode
from mctd.eval.cells import load_model_and_task
from mctd.planners.registry import build_planner, model_preset
from mctd.performer.cube_task import attach_performer

torch.set_num_threads(1)
(key, value), cubes = sys.argv[1].split("="), sys.argv[2]
seeds = [int(s) for s in sys.argv[3].split(",")]
tasks = [int(t) for t in sys.argv[4].split(",")] if len(sys.argv) > 4 else None
pairs = list(zip(tasks, seeds)) if tasks and len(tasks) == len(seeds) else \
    [(t, s) for s in seeds for t in (tasks or [1, 2, 3, 4, 5])]
model, task = load_model_and_task(model_preset("mctd_replanning", "cpu", f"cube-{cubes}"), f"cube-{cubes}")
task, performer = attach_performer(task, "cpu")
target = task if key.startswith("task.") else task.performer
key = key.removeprefix("task.")
if not hasattr(target, key):
    raise SystemExit(f"{type(target).__name__} has no setting {key!r}")
setattr(target, key, float(value))
planner, horizon, _ = build_planner("mctd_replanning", model, task, {"stop_on": "simulation", "subplans": 5})
env = task.make_env()
out = []
for tid, seed in pairs:
    r = run_episode(task, planner, tid, seed, horizon, env=env)
    out.append((tid, seed, r["success"], r["steps"]))
    print(out[-1], flush=True)
print(key, value, "success", np.mean([o[2] for o in out]), "of", len(out))
