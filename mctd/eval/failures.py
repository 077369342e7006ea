"""Where an open-loop plan's failed episode went wrong, from its plan and rollout (issue: Table 1).

The planner never sees the maze map (Sec. 5.2: it knows the start, the goal and its own plans);
the walls are used here only to measure. One class per failed episode, checked in this order:

- `no_goal_plan`: the search returned no plan that reaches the goal without warping (the plan
  evaluator's value is 0: the search was exhausted or stopped without a solution). Two shares
  split it (NO_GOAL_SPLIT): `goal_past_warp`, the plan does come within the goal radius, but only
  after its first warp (a single-shot planner executes such a plan anyway), and `warp_at_start`,
  its first warp is the step from the start to frame 0 (the plan does not begin at the start).
- `wall_crossing`: the plan reaches the goal but its path, from the start to the goal frame, runs
  through a wall.
- `too_fast`: the plan reaches the goal through free space but some step between planned frames is
  longer than the point can move in `frame_stride` env steps (a warp the evaluator's threshold lets
  pass: the sparse threshold 2.0 admits plans up to ~1.4x the point's top speed).
- `controller`: a feasible plan (free path, reachable speed) that the PD controller did not follow
  to the goal; `stray` is how far the rollout got from the planned path, `stray_at` where.
"""
from __future__ import annotations

from collections import Counter

import numpy as np

from mctd.tasks.pointmaze import ENV_STEP_SCALE

FAILURE_CLASSES = ("no_goal_plan", "wall_crossing", "too_fast", "controller")
NO_GOAL_SPLIT = ("goal_past_warp", "warp_at_start")  # shares of the no_goal_plan failures (their fields)


def top_frame_step(frame_stride: int) -> float:
    """The longest move of the point in `frame_stride` env steps: each step moves qpos by
    ENV_STEP_SCALE * action with every action component in [-1, 1] (the diagonal is longest)."""
    return frame_stride * ENV_STEP_SCALE * float(np.sqrt(2.0))


def path_distance(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance of each point (N, 2) to the polyline through `path` (T, 2)."""
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.einsum("nsd,sd->ns", points[:, None] - a[None], ab) / np.maximum((ab * ab).sum(-1), 1e-12)
    nearest = a[None] + np.clip(t, 0.0, 1.0)[..., None] * ab[None]
    return np.linalg.norm(points[:, None] - nearest, axis=-1).min(axis=1)


def classify_failure(task, plan: np.ndarray, start: np.ndarray, goal: np.ndarray, rollout: np.ndarray) -> dict:
    """The failure class of one episode that executed `plan` (frames, >= 2) open loop from `start`
    and produced `rollout` (env steps + 1, >= 2) without reaching `goal`, with its measurements."""
    plan, start, goal = np.asarray(plan)[:, :2], np.asarray(start)[:2], np.asarray(goal)[:2]
    rollout = np.asarray(rollout)[:, :2]
    t = task.goal_step(plan, start, goal)
    out = dict(goal_frame=t, end_distance=float(np.linalg.norm(rollout[-1] - goal)))
    if t is None:
        warp = task.first_warp(plan, start)  # no frame before it is near the goal (t is None)
        near = np.linalg.norm(plan - goal, axis=-1) < task.goal_radius
        return dict(out, failure="no_goal_plan", warp_frame=warp, goal_past_warp=bool(near.any()),
                    warp_at_start=warp == 0)
    path = np.concatenate([start[None], plan[: t + 1]], axis=0)
    touch = task.geometry.wall_touch(path)
    if touch is not None:
        return dict(out, failure="wall_crossing", wall_depth=touch["depth"], wall_cell=touch["cell"])
    steps = np.linalg.norm(np.diff(path, axis=0), axis=-1)
    if steps.max() > top_frame_step(task.frame_stride):
        return dict(out, failure="too_fast", top_step=float(steps.max()),
                    reachable_step=top_frame_step(task.frame_stride))
    gaps = path_distance(rollout, path)
    worst = int(np.argmax(gaps))
    return dict(out, failure="controller", stray=float(gaps[worst]), stray_step=worst,
                stray_at=[float(v) for v in rollout[worst]],
                stray_cell=[int(v) for v in task.geometry.xy_to_ij(rollout[worst])])


def failure_counts(classified: list[dict]) -> dict[str, int]:
    """{class: episodes} over FAILURE_CLASSES (zeros included), in that order."""
    counts = Counter(c["failure"] for c in classified)
    return {k: counts.get(k, 0) for k in FAILURE_CLASSES}
