"""Offline regeneration of OGBench's point-maze datasets (`navigate` and `stitch` recipes).

OGBench's datasets cannot be downloaded here, so we rerun its recipe: every episode starts in a
uniformly random free cell; the goal is a random vertex cell (`navigate`) or a random cell at most
4 cells away (`stitch`); each step's action is the unit vector towards the env's BFS-oracle subgoal
plus N(0, action_noise^2) noise, clipped to [-1, 1]; on success a new goal is drawn. The env keeps
its own start/goal noise here (the dataset has it; only evaluation removes it).

Generation is deterministic given the seed, written in chunks of episodes (a killed run resumes
from its last finished chunk) and published atomically as one `.npz`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from mctd.diffusion.windows import PlanWindows
from mctd.errors import choice
from mctd.io import cache_dir
from mctd.tasks import episode_files
from mctd.tasks.maze_geometry import MazeGeometry
from mctd.tasks.pointmaze import DATASETS, MAZES, STITCH, PointMaze, make_ogbench_env

KEYS = {"observations": np.float32, "actions": np.float32, "terminals": np.float32,
        "qpos": np.float32, "qvel": np.float32}
STITCH_HOP_CELLS = 4        # stitch goals lie at most this many cells (BFS) from the start
POINT_DIMS = dict(observations=2, actions=2, qpos=2, qvel=2)


def recipe(maze: str, dataset: str = "navigate", episodes: int | None = None,
           episode_length: int | None = None, action_noise: float = 0.5, seed: int = 0,
           split: str = "train") -> dict:
    """The full description of one dataset; also its cache key and the checkpoint's provenance.

    Defaults are OGBench's sizes; the validation split has 10% as many episodes and another seed.
    """
    if maze not in MAZES:
        raise choice("maze", maze, MAZES)
    if dataset not in DATASETS:
        raise choice("dataset", dataset, DATASETS)
    if split not in ("train", "val"):
        raise choice("split", split, ("train", "val"))
    size = MAZES[maze] if dataset == "navigate" else STITCH
    episodes = int(episodes if episodes is not None else size["episodes"])
    if split == "val":
        episodes = max(1, episodes // 10)
    return dict(maze=maze, dataset=dataset, episodes=episodes,
                episode_length=int(episode_length or size["episode_length"]),
                action_noise=float(action_noise), seed=int(seed) + (10_000 if split == "val" else 0),
                split=split)


def dataset_path(rec: dict, root: Path | None = None) -> Path:
    root = Path(root) if root is not None else cache_dir()
    name = (f"pointmaze-{rec['maze']}-{rec['dataset']}-{rec['split']}-e{rec['episodes']}"
            f"-l{rec['episode_length']}-n{rec['action_noise']:g}-s{rec['seed']}.npz")
    return root / "datasets" / name


def oracle_direction(u) -> np.ndarray:
    """The unit direction from the agent to the env's BFS-oracle subgoal toward its current goal."""
    xy = u.get_xy()
    subgoal, _ = u.get_oracle_subgoal(xy, u.cur_goal_xy)
    return (subgoal - xy) / (np.linalg.norm(subgoal - xy) + 1e-6)


def navigate_episode(env, geometry: MazeGeometry, rec: dict, rng: np.random.Generator, policy,
                     dims: dict[str, int]) -> dict:
    """Roll out one data-collection episode of OGBench's maze recipes (point and ant alike).

    Start in a random free cell, goal a random vertex cell (navigate) or a cell at most
    STITCH_HOP_CELLS away (stitch), a new one on every success; each step the agent is told the
    unit direction to the env's BFS-oracle subgoal: `policy(env, ob, direction, rng)` returns the
    (noisy, clipped) action. `dims`: the width of each stored array (observations, actions, qpos,
    qvel); each step stores the state before the action."""
    free = geometry.free_cells()
    vertices = geometry.vertex_cells()

    def pick_goal(from_ij):
        if rec["dataset"] == "navigate":
            return vertices[rng.integers(len(vertices))]
        dist = geometry.cell_distances(tuple(from_ij))
        near = [c for c in free if 0 < dist[c] <= STITCH_HOP_CELLS]
        return near[rng.integers(len(near))]

    init_ij = free[rng.integers(len(free))]
    goal_ij = pick_goal(init_ij)
    np.random.seed(int(rng.integers(2**31)))  # OGBench's noise uses the global numpy RNG
    env.action_space.seed(int(rng.integers(2**31)))
    ob, _ = env.reset(seed=int(rng.integers(2**31)), options=dict(task_info=dict(init_ij=init_ij, goal_ij=goal_ij)))
    u = env.unwrapped
    n = rec["episode_length"]
    out = {k: np.zeros((n, dims[k]), np.float32) for k in ("observations", "actions", "qpos", "qvel")}
    out["terminals"] = np.zeros(n, np.float32)
    for t in range(n):
        action = policy(env, ob, oracle_direction(u), rng)
        out["observations"][t] = ob
        out["qpos"][t] = u.data.qpos
        out["qvel"][t] = u.data.qvel
        out["actions"][t] = action
        ob, _, _, _, info = env.step(action)
        if info["success"]:
            u.set_goal(goal_ij=pick_goal(geometry.xy_to_ij(u.get_xy())))
    out["terminals"][-1] = 1.0
    return out


def _oracle_step(rec: dict):
    """The point's data policy: the oracle's direction + N(0, action_noise^2), clipped to [-1, 1]."""
    return lambda env, ob, direction, rng: np.clip(direction + rng.normal(0.0, rec["action_noise"], 2), -1.0, 1.0)


def generate(rec: dict, root: Path | None = None, chunk_episodes: int = 50, progress: bool = True) -> Path:
    """Generate the dataset `rec` (see `recipe`) unless it exists; return its path. Resumable."""
    geometry = {}

    def make_env():
        env = make_ogbench_env(rec["maze"], noise=True, max_episode_steps=rec["episode_length"] + 1,
                               terminate_at_goal=False)
        geometry["maze"] = MazeGeometry(np.array(env.unwrapped.maze_map, dtype=int))
        return env

    return episode_files.generate(dataset_path(rec, root), rec["episodes"], rec["seed"], KEYS, make_env,
                                  lambda env, rng: navigate_episode(env, geometry["maze"], rec, rng, _oracle_step(rec),
                                                                    POINT_DIMS),
                                  chunk_episodes, progress)


def load(path: Path, rec: dict | None = None) -> dict[str, np.ndarray]:
    """Load and check a dataset file: keys, dtypes and (episodes, length, 2) shapes.

    Raises ConfigError naming the problem for a missing, truncated or malformed file.
    """
    return episode_files.load(path, KEYS, feature_dims={"observations": 2},
                              shape=None if rec is None else (rec["episodes"], rec["episode_length"]),
                              how_to_make="generate it with mctd.tasks.pointmaze_data.generate")


def load_or_generate(rec: dict, root: Path | None = None, progress: bool = True) -> dict[str, np.ndarray]:
    return load(generate(rec, root, progress=progress), rec)


def plan_dataset(task: PointMaze, episodes: int | None = None, seed: int = 0, root: Path | None = None,
                 progress: bool = True) -> PlanWindows:
    """The task's dataset (see `recipe`) as windows of its horizon and frame stride (`PlanDataset`)."""
    rec = recipe(task.maze, task.dataset, episodes=episodes, seed=seed)
    data = load_or_generate(rec, root, progress=progress)
    return PlanWindows(data["observations"], task.horizon, task.frame_stride, task=task.name, recipe=rec)
