"""The performer alone (issue: measure it before planning with it): reaching subgoals taken from
held-out play trajectories.

A trial restores the simulator to a validation episode's state at step t (qpos, qvel), takes the
cube that moves most over the next `ahead` steps, and gives the performer that cube's position at
t + ahead as its goal; it succeeds if the cube comes within `radius` (units; 0.4 = the env's 4 cm
success threshold) of the goal within `budget` x ahead steps. Trials whose cube moves less than
`min_travel` are skipped (nothing to do).
"""
from __future__ import annotations

import mujoco
import numpy as np
import torch

from mctd.performer.goal_data import cube_slice, features
from mctd.tasks import cube_data


def restore(env, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """Set the simulator to (qpos, qvel) and return that state's observation."""
    u = env.unwrapped
    u._data.qpos[:] = qpos
    u._data.qvel[:] = qvel
    mujoco.mj_forward(u._model, u._data)
    return u.compute_observation()


def subgoal_trials(policy, cubes: str, data: dict, ahead: int, trials: int = 50, budget: int = 2,
                   radius: float = 0.4, min_travel: float = 0.4, seed: int = 0) -> dict:
    """Success of `policy` at reaching `trials` dataset subgoals `ahead` env steps away."""
    rng = np.random.default_rng(seed)
    gen = torch.Generator().manual_seed(seed)
    obs, qpos, qvel = data["observations"], data["qpos"], data["qvel"]
    positions = cube_data.cube_positions(obs, cubes).reshape(*obs.shape[:2], -1, 3)
    env = cube_data.make_env(cubes, "data_collection", max_episode_steps=10**6)
    env.reset(seed=seed)
    hits, distances, done = 0, [], 0
    while done < trials:
        ep, t = int(rng.integers(obs.shape[0])), int(rng.integers(obs.shape[1] - ahead))
        travel = np.linalg.norm(positions[ep, t + ahead] - positions[ep, t], axis=-1)
        cube = int(travel.argmax())
        if travel[cube] < min_travel:
            continue
        goal = positions[ep, t + ahead, cube]
        ob = restore(env, qpos[ep, t], qvel[ep, t])
        best = np.inf
        for _ in range(budget * ahead):
            action = policy.act(torch.from_numpy(features(ob, cube, goal)), gen).numpy()
            ob, *_ = env.step(action)
            here = ob[cube_slice(cube)][:3]
            best = min(best, float(np.linalg.norm(here - goal)))
            if best < radius:
                break
        hits += best < radius
        distances.append(best)
        done += 1
    env.close()
    return dict(cubes=cubes, ahead=ahead, trials=trials, budget=budget, radius=radius,
                success=hits / trials, median_closest=float(np.median(distances)))
