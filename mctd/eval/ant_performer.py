"""The ant performer alone (issue 38: measured before any planning with it).

- `subgoal_trials`: a trial restores the simulator to a held-out navigate state (qpos, qvel at step t;
  never one where the ant lies fallen over, whose own later position is where it already is) and
  asks the performer for the ant's own (x, y) `ahead` env steps later in that episode; it succeeds
  if the ant comes within `radius` of it within `budget` x ahead steps (the authors'
  performer is asked for the plan's point 10 steps ahead and advances within 1.0 of it).
- `oracle_trials`: each evaluation task played with a plan that no planner made: the BFS oracle's
  shortest corridor from start to goal (`MazeGeometry.shortest_path`), its points as far apart as the
  ant moves between planned frames in the data, followed by the `AntPerformer` exactly as Table 1's
  episodes are (`run_episode`). The success is the performer's ceiling on each maze: what a planner
  can reach with it when its plan is perfect.
"""
from __future__ import annotations

import time

import numpy as np
import torch

from mctd.errors import ConfigError
from mctd.eval.episodes import run_episode
from mctd.performer.ant_goals import ant_features
from mctd.performer.ant_task import AntPerformer
from mctd.performer.training import ANT_KIND, load_performer
from mctd.tasks import antmaze_data
from mctd.planners.base import PlanResult
from mctd.tasks.antmaze import AntMaze


def data_step(data: dict) -> float:
    """The median distance the ant's (x, y) moves in one env step of navigate `data`."""
    xy = data["observations"][..., :2]
    return float(np.median(np.linalg.norm(np.diff(xy, axis=1), axis=-1)))


def subgoal_trials(policy, maze: str, data: dict, ahead: int = 10, trials: int = 100, budget: int = 3,
                   radius: float = 1.0, seed: int = 0) -> dict:
    """Success of the performer `policy` at reaching `trials` held-out subgoals `ahead` env steps away."""
    rng = np.random.default_rng(seed)
    gen = torch.Generator().manual_seed(seed)
    obs, qpos, qvel = data["observations"], data["qpos"], data["qvel"]
    if obs.shape[1] <= ahead:
        raise ConfigError(f"subgoals {ahead} env steps ahead need episodes longer than the data's {obs.shape[1]} steps")
    upright = np.argwhere(~antmaze_data.fallen(obs[:, :obs.shape[1] - ahead]))  # a fallen ant's
    if not len(upright):                                                # "later position" is where it lies
        raise ConfigError(f"the ant is fallen over (torso below {antmaze_data.FALLEN_HEIGHT}) in every state of the data")
    env = antmaze_data.make_env(maze, 10**6)
    env.reset(seed=seed)
    u = env.unwrapped
    hits, closest, steps, away = 0, [], [], []
    try:
        for _ in range(trials):
            ep, t = (int(i) for i in upright[rng.integers(len(upright))])
            goal = obs[ep, t + ahead, :2].astype(np.float64)
            u.set_state(qpos[ep, t].astype(np.float64), qvel[ep, t].astype(np.float64))
            ob, best, taken = u.get_ob(), np.inf, 0
            away.append(float(np.linalg.norm(ob[:2] - goal)))
            while taken < budget * ahead and best >= radius:
                ob, *_ = env.step(policy.act(torch.from_numpy(ant_features(ob, goal)), gen).numpy())
                taken += 1
                best = min(best, float(np.linalg.norm(ob[:2] - goal)))
            hits += best < radius
            closest.append(best)
            steps.append(taken)
    finally:
        env.close()
    return dict(maze=maze, ahead=ahead, trials=trials, budget=budget, radius=radius, success=hits / trials,
                median_start_distance=float(np.median(away)), median_closest=float(np.median(closest)),
                median_steps=float(np.median(steps)))


class OraclePlanner:
    """Plans the BFS oracle's shortest corridor from the ant's position to the goal, frames
    `spacing` apart (the planner interface's `plan`, no denoiser)."""

    name = "oracle"

    def __init__(self, task: AntMaze, spacing: float):
        self.geometry, self.spacing = task.geometry, float(spacing)

    def plan(self, task, observation, goal, generator, elapsed: int = 0) -> PlanResult:
        t0 = time.perf_counter()
        path = self.geometry.shortest_path(np.asarray(observation)[:2], np.asarray(goal)[:2], self.spacing)
        return PlanResult(plan=path[1:] if len(path) > 1 else path, nfe=0, seconds=time.perf_counter() - t0)


def oracle_trials(policy, maze: str, data: dict, frame_stride: int = 5, task_ids=(1, 2, 3, 4, 5),
                  seeds=(0,)) -> list[dict]:
    """Each evaluation task (and seed) played by the performer `policy` following the oracle's plan,
    planned once (open loop, Table 1's episode cap): [{task_id, seed, success, steps, fallen}] (fallen:
    the ant ended the episode on its back, `AntMaze.episode_notes`)."""
    task = AntMaze(maze, frame_stride=frame_stride)
    task.performer = AntPerformer(policy, frame_stride)
    planner = OraclePlanner(task, data_step(data) * frame_stride)
    env = task.make_env()
    out = []
    try:
        for task_id in task_ids:
            for seed in seeds:
                result = run_episode(task, planner, task_id, seed, task.episode_steps, env=env)
                out.append(dict(task_id=task_id, seed=seed, success=bool(result["success"]), steps=int(result["steps"]),
                                fallen=result["fallen"]))
    finally:
        env.close()
    return out


def performer_report(directory, expert, dataset_root=None, trials: int = 100, seeds: int = 5, frame_stride: int = 5,
                     progress: bool = False, maze: str | None = None) -> dict:
    """The ant performer in `directory` measured alone on its maze: `trials` held-out subgoals 10 (the
    plan's point ahead) and 50 env steps away, from the validation split of the navigate data it
    learnt from (generated by `expert` = (policy, weights id), the expert of that data, if missing),
    and the oracle's plan on each evaluation task (`seeds` seeds; plans `frame_stride` apart). `maze`,
    given, must be the maze the performer learnt."""
    policy, config = load_performer(directory, ANT_KIND)
    train = config["data"]
    if maze is not None and maze != train["maze"]:
        raise ConfigError(f"{directory} is the performer of antmaze-{train['maze']}, not of antmaze-{maze}")
    if expert[1] != train["expert"]:
        raise ConfigError(f"{directory} learnt from the data of expert {train['expert']}, not of the given expert "
                          f"{expert[1]}: give that expert")
    rec = antmaze_data.recipe(train["maze"], train["expert"], train["episodes"], train["episode_length"],
                              train["action_noise"], seed=train["seed"], split="val")
    val = antmaze_data.load(antmaze_data.generate(rec, expert[0], dataset_root, progress=progress), rec)
    rows = oracle_trials(policy, train["maze"], val, frame_stride, seeds=tuple(range(seeds)))
    return dict(maze=train["maze"], performer_step=config["step"], validation=rec,
                subgoals=[subgoal_trials(policy, train["maze"], val, ahead, trials) for ahead in (10, 50)],
                oracle=dict(success=float(np.mean([r["success"] for r in rows])), episodes=rows))
