"""Lever: the performer's goal at least DIST units from the cube (`CubePerformer.subgoal_distance`), MCTD-Replanning.

    python experiments/cubes/lever_subgoal_distance.py 0.5 double 0,1

Prints each episode (task, seed, success, steps) and the mean; the same episodes as the sweep's
`mctd_replanning` column with the performer's goal moved on past plan points near the cube.
"""
import sys, json, numpy as np, torch
from mctd.eval.episodes import run_episode
from mctd.eval.sweep import load_model_and_task
from mctd.planners.registry import build_planner, model_preset
from mctd.tasks.cube_performer import attach_performer
torch.set_num_threads(1)
dist, cubes, seeds = float(sys.argv[1]), sys.argv[2], [int(s) for s in sys.argv[3].split(",")]
model, task = load_model_and_task(model_preset("mctd_replanning", "cpu", f"cube-{cubes}"), f"cube-{cubes}")
task, performer = attach_performer(task, "cpu")
task.performer.subgoal_distance = dist
planner, horizon, _ = build_planner("mctd_replanning", model, task, {"stop_on": "simulation", "subplans": 5})
env = task.make_env()
out = []
for seed in seeds:
    for tid in task.task_ids:
        r = run_episode(task, planner, tid, seed, horizon, env=env)
        out.append((tid, seed, r["success"], r["steps"])); print(out[-1], flush=True)
print("dist", dist, "success", np.mean([o[2] for o in out]))
