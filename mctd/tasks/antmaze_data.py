"""Offline regeneration of OGBench's ant-maze `navigate` datasets (issue 38).

OGBench's recipe (data_gen_scripts/generate_locomaze.py) with its maze loop shared with the point
maze (`pointmaze_data.navigate_episode`): the directional ant expert is fed the ant's state without
x, y plus the unit direction to the BFS-oracle subgoal; its mean action gets N(0, 0.2^2) noise and
is clipped to [-1, 1]. 1000 episodes of 1001 steps (medium, large), 500 of 2001 (giant), + 10 %
validation; observations are the env's 29-D states (x, y first), qpos 15-D, qvel 14-D.

The expert is handed in as a function (`policy`: ant state without x, y + direction -> mean action;
`mctd.expert` builds it from a trained expert), and its weights' identity is part of the recipe,
so data from another expert is another dataset. Generation is seeded, chunked and resumable like
the point maze's (`episode_files`).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from mctd.diffusion.windows import PlanWindows
from mctd.errors import choice
from mctd.io import cache_dir
from mctd.tasks import episode_files
from mctd.tasks.maze_geometry import MazeGeometry
from mctd.tasks.pointmaze_data import KEYS, navigate_episode, oracle_direction

ANT_MAZES = {"medium": dict(episodes=1000, episode_length=1001), "large": dict(episodes=1000, episode_length=1001),
             "giant": dict(episodes=500, episode_length=2001)}
ANT_DIMS = dict(observations=29, actions=8, qpos=15, qvel=14)
FALLEN_HEIGHT = 0.3  # torso height (observation 2) below which the ant lies on its back: no expert action
                     # rights it (medium's navigate data moves a median 0.0002 a step there, 0.14 upright)


def fallen(observations) -> np.ndarray:
    """Per ant observation (..., 29): does the ant lie fallen over (torso below FALLEN_HEIGHT)?"""
    return np.asarray(observations)[..., 2] < FALLEN_HEIGHT


def make_env(maze: str, max_episode_steps: int):
    """OGBench's `antmaze-<maze>-v0` (its own start/goal noise kept: the dataset has it)."""
    import gymnasium
    import ogbench  # noqa: F401  (registers the OGBench environments)

    if maze not in ANT_MAZES:
        raise choice("ant maze", maze, ANT_MAZES)
    return gymnasium.make(f"antmaze-{maze}-v0", terminate_at_goal=False, max_episode_steps=max_episode_steps)


def recipe(maze: str, expert: str, episodes: int | None = None, episode_length: int | None = None,
           action_noise: float = 0.2, seed: int = 0, split: str = "train") -> dict:
    """The full description of one dataset (its cache key); `expert`: the expert's weights id."""
    if maze not in ANT_MAZES:
        raise choice("ant maze", maze, ANT_MAZES)
    if split not in ("train", "val"):
        raise choice("split", split, ("train", "val"))
    size = ANT_MAZES[maze]
    episodes = int(episodes if episodes is not None else size["episodes"])
    if split == "val":
        episodes = max(1, episodes // 10)
    return dict(maze=maze, dataset="navigate", episodes=episodes,
                episode_length=int(episode_length or size["episode_length"]), action_noise=float(action_noise),
                seed=int(seed) + (10_000 if split == "val" else 0), split=split, expert=str(expert))


def dataset_path(rec: dict, root: Path | None = None) -> Path:
    root = Path(root) if root is not None else cache_dir()
    name = (f"antmaze-{rec['maze']}-navigate-{rec['split']}-e{rec['episodes']}-l{rec['episode_length']}"
            f"-n{rec['action_noise']:g}-s{rec['seed']}-x{rec['expert']}.npz")
    return root / "datasets" / name


def expert_mean(policy, ob, direction) -> np.ndarray:
    """The expert's mean action on its input: the ant's state without x, y, then the direction."""
    return policy(np.concatenate([np.asarray(ob, dtype=np.float64)[2:], direction]))


def expert_step(policy, noise: float):
    """The data policy: the expert's mean action + N(0, noise^2), clipped to [-1, 1]."""
    def act(env, ob, direction, rng):
        mean = expert_mean(policy, ob, direction)
        return np.clip(mean + rng.normal(0.0, noise, mean.shape), -1.0, 1.0)
    return act


def generate(rec: dict, policy, root: Path | None = None, chunk_episodes: int = 50, progress: bool = True) -> Path:
    """Generate the dataset `rec` with the expert `policy` unless it exists; return its path."""
    geometry = {}

    def make():
        env = make_env(rec["maze"], rec["episode_length"] + 1)
        geometry["maze"] = MazeGeometry(np.array(env.unwrapped.maze_map, dtype=int))
        return env

    step = expert_step(policy, rec["action_noise"])
    return episode_files.generate(dataset_path(rec, root), rec["episodes"], rec["seed"], KEYS, make,
                                  lambda env, rng: navigate_episode(env, geometry["maze"], rec, rng, step, ANT_DIMS),
                                  chunk_episodes, progress)


def load(path: Path, rec: dict | None = None) -> dict[str, np.ndarray]:
    """Load and check a dataset file (keys, dtypes, (episodes, length, 29) observations)."""
    return episode_files.load(path, KEYS, feature_dims={"observations": ANT_DIMS["observations"]},
                              shape=None if rec is None else (rec["episodes"], rec["episode_length"]),
                              how_to_make="generate it with `python -m mctd generate antmaze-<maze> --expert DIR`")


def oracle_reach(maze: str, policy, task_ids=(1, 2, 3, 4, 5), max_steps: int = 1000, seed: int = 0) -> list[dict]:
    """The expert's ceiling on each evaluation task: fed the noiseless direction to the BFS oracle's
    subgoal (no action noise), does the ant reach the goal (the env's `success`) within `max_steps`?
    One seeded episode per task; [{task_id, success, steps}]."""
    env = make_env(maze, max_steps)
    u, out = env.unwrapped, []
    try:
        for task_id in task_ids:
            np.random.seed(seed)  # OGBench's reset draws its start noise and stabilising steps here
            ob, _ = env.reset(seed=seed, options=dict(task_id=task_id))
            success, steps, done = False, 0, False
            while not (success or done):
                action = np.clip(expert_mean(policy, ob, oracle_direction(u)), -1.0, 1.0)
                ob, _, terminated, truncated, info = env.step(action)
                steps += 1
                success, done = bool(info["success"]), terminated or truncated
            out.append(dict(task_id=task_id, success=success, steps=steps))
    finally:
        env.close()
    return out


def plan_dataset(task, expert, episodes: int | None = None, seed: int = 0, root: Path | None = None,
                 progress: bool = True) -> PlanWindows:
    """The ant task's navigate data (generated by `expert` = (policy, weights id) if missing) as
    windows of its horizon and frame stride over the ant's (x, y), what the authors plan."""
    policy, weights = expert
    rec = recipe(task.maze, weights, episodes, seed=seed)
    data = load(generate(rec, policy, root, progress=progress), rec)
    return PlanWindows(np.ascontiguousarray(data["observations"][..., :2]), task.horizon, task.frame_stride,
                       task=task.name, recipe=rec)

