"""Where the ant's MCTD failures go (issue 38): each listed failed episode of Table 1's MCTD column re-run
with its plan, rollout and full observations kept; printed: the plan's class by the point maze's failure
classifier (no goal plan / through a wall / too fast / controller), when the ant fell, how far its
performer's target was then, and the plan's frame steps (the data's median 0.64 a frame).

Run from the repository root: python experiments/ant_maze/why_fallen.py MAZE TRIAL TASK:SEED ...
"""
import sys

import numpy as np
import torch

from mctd.eval.cells import prepare_cell
from mctd.eval.episodes import run_episode
from mctd.eval.failures import classify_failure
from mctd.tasks.antmaze_data import fallen

torch.set_num_threads(1)
maze, trial, episodes = sys.argv[1], int(sys.argv[2]), [tuple(map(int, a.split(":"))) for a in sys.argv[3:]]
cell = prepare_cell("cpu", f"antmaze-{maze}", "MCTD", "mctd", {"performer_trial": trial})
task, seen = cell.task, []
act = task.act
task.act = lambda obs, plan, t: (seen.append((obs.copy(), task.performer.goal(obs, plan))), act(obs, plan, t))[1]
for task_id, seed in episodes:
    seen.clear()
    ep = run_episode(task, cell.planner, task_id, seed, cell.horizon, keep_trajectory=True)
    plan, start = ep["plans"][0]["plan"], ep["plans"][0]["start"]
    kind = classify_failure(task, plan, start, ep["goal"], ep["rollout"]) if not ep["success"] else {"failure": "-"}
    steps = np.linalg.norm(np.diff(np.concatenate([start[None, :2], plan[:, :2]]), axis=0), axis=1)
    obs = np.stack([o for o, _ in seen])
    down = np.flatnonzero(fallen(obs))
    line = (f"task {task_id} seed {seed}: success {ep['success']:.0f}, {ep['steps']} steps, plan {len(plan)} frames "
            f"(step median {np.median(steps):.2f}, max {steps.max():.2f}), class {kind['failure']}")
    if len(down):
        t = int(down[0])
        target_gap = np.linalg.norm(seen[t][1] - obs[t, :2])
        gaps = [np.linalg.norm(g - o[:2]) for o, g in seen[max(0, t - 30):t]]
        line += (f"; fell at step {t} at ({obs[t, 0]:.1f}, {obs[t, 1]:.1f}), target then {target_gap:.2f} away "
                 f"(max {max(gaps, default=0):.2f} over the 30 steps before)")
    print(line, flush=True)
