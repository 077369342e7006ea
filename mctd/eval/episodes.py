"""Run one evaluation episode: plan, execute open loop for `open_loop_horizon` steps, replan.

Everything is seeded from (seed, task_id): torch, numpy and the env, so an episode reruns
identically on the same machine. Success is the env's own `info['success']`.
"""
from __future__ import annotations

import time

import numpy as np
import torch

from mctd.planners.base import Planner
from mctd.tasks.base import Task


def run_episode(task: Task, planner: Planner, task_id: int, seed: int, open_loop_horizon: int,
                env=None, keep_trajectory: bool = False) -> dict:
    """Returns success, steps, planning seconds, NFE, searches and replans (+ plans and rollout)."""
    torch.manual_seed(seed)
    np.random.seed(seed)
    gen = torch.Generator().manual_seed(seed * 1000 + task_id)
    own_env = env is None
    env = env or task.make_env()
    obs, goal = task.reset(env, task_id, seed)
    rollout, plans = [task.planned_state(obs)], []
    success, steps, seconds, nfe, searches, replans, value = False, 0, 0.0, 0, 0, 0, 0.0
    t_episode = time.perf_counter()
    while steps < task.episode_steps and not success:
        result = planner.plan(task, obs, goal, gen, elapsed=steps)
        replans += 1
        seconds += result.seconds
        nfe += result.nfe
        searches += result.searches
        value = result.value
        plans.append(dict(start=task.planned_state(obs), plan=result.plan, value=result.value, tree=result.tree,
                          chosen=result.info.get("chosen")))
        for k in range(open_loop_horizon):
            obs, _, terminated, truncated, info = env.step(task.act(obs, result.plan, k))
            steps += 1
            rollout.append(task.planned_state(obs))
            if info.get("success"):
                success = True
            if success or terminated or truncated or steps >= task.episode_steps:
                break
        if truncated:
            break
    if own_env:
        env.close()
    record = dict(success=float(success), steps=steps, planning_seconds=round(seconds, 4), nfe=nfe,
                  searches=searches, replans=replans, episode_seconds=round(time.perf_counter() - t_episode, 3),
                  last_plan_value=round(float(value), 4),  # the evaluator's r(x) of the last plan: > 0 reaches the goal
                  **task.episode_notes(obs))
    if keep_trajectory:
        record["rollout"] = np.array(rollout)
        record["plans"] = plans
        record["goal"] = goal
    return record
