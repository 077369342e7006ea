"""Probe: how do MCTD's wall-crossing plans cross (Table 1, our configuration)? For each (maze, task,
seed) re-run one episode with the plan kept; print the plan's largest frame step, the reachable step,
the wall depth and where the first wall-touching segment is, against the evaluator's warp threshold.
Usage: python experiments/table1_levers/wall_probe.py MAZE TASK_ID SEED [KEY=VALUE ...]"""
import numpy as np
from probe_args import probe_episode

from mctd.eval.failures import top_frame_step

task, ep = probe_episode()
first = ep["plans"][0]
plan, start = np.asarray(first["plan"])[:, :2], np.asarray(first["start"])[:2]
t = task.goal_step(plan, start, np.asarray(ep["goal"])[:2])
path = np.concatenate([start[None], plan[: (t if t is not None else len(plan)) + 1]])
steps = np.linalg.norm(np.diff(path, axis=0), axis=-1)
touch = task.geometry.wall_touch(path)
seg = touch["segment"] if touch else None
print(dict(success=ep["success"], searches=ep["searches"], goal_frame=t, top_step=round(float(steps.max()), 2),
           reachable=round(top_frame_step(task.frame_stride), 2), step_at_touch=None if seg is None else round(float(steps[seg]), 2),
           touch=touch, steps_near=None if seg is None else np.round(steps[max(0, seg - 3): seg + 4], 2).tolist()))
