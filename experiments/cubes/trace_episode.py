"""Re-run one Table 2 episode with its plans and rollout kept and print them (how failures were traced).

    python experiments/cubes/trace_episode.py cube-single mctd_replanning "{'stop_on': 'simulation', 'subplans': 5}" 2 1

Prints each plan (every 3rd frame), the one-cube moves the performer cuts it into, and the rollout's
cube positions every 8 env steps. Uses the committed checkpoints (the same episode the sweep stored).
An optional sixth argument sets `CubePerformer` settings, e.g. "{'carry_slides': 1.0}".
"""
import sys

import numpy as np
import torch

from mctd.eval.episodes import run_episode
from mctd.eval.cells import load_model_and_task
from mctd.planners.registry import build_planner, model_preset
from mctd.performer.cube_task import attach_performer, plan_moves

torch.set_num_threads(1)
task_name, method, overrides, task_id, seed = sys.argv[1], sys.argv[2], eval(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
model, task = load_model_and_task(model_preset(method, "cpu", task_name), task_name)
task, performer = attach_performer(task, "cpu")
for key, value in (eval(sys.argv[6]) if len(sys.argv) > 6 else {}).items():
    setattr(task.performer, key, value)
planner, horizon, _ = build_planner(method, model, task, overrides)
record = run_episode(task, planner, task_id, seed, horizon, keep_trajectory=True)
print("success", record["success"], "steps", record["steps"], "goal", record["goal"].round(2), performer)
for i, p in enumerate(record["plans"]):
    moves = plan_moves(p["plan"], p["start"], task.n, task.moving_step, task.performer.min_travel)
    print(i, "start", p["start"].round(2), "value", round(p["value"], 2), "frames", len(p["plan"]), "moves", moves)
    print("   plan", np.round(p["plan"][::3], 1).tolist())
print("rollout", np.round(record["rollout"][::8], 2).tolist())
