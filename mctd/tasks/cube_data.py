"""Offline regeneration of OGBench's cube `play` datasets (paper Sec. 5.3; OGBench's play recipe).

The datasets cannot be downloaded here, so we rerun OGBench's recipe with the oracle its package
ships: the env in `data_collection` mode, `CubePlanOracle(noise=0.1, noise_smoothing=0.5)` (a
keyframe plan with temporally smoothed noise), 1001-step episodes, a new target whenever the oracle
finishes, stacked on another cube with a per-episode probability p_stack ~ U(STACKING[cubes]).
Sizes are OGBench's (1000 / 1000 / 3000 / 5000 episodes, + 10 % validation) or, with
`size="cpu"`, CUBES[cubes]["cpu_episodes"] (a deviation sized for 2-core machines: ~120-190 env
steps per CPU-second, so OGBench's sizes are 1.6 / 2.1 / 6 / 13 CPU-hours).

Generation is deterministic given the seed, chunked and resumable (`episode_files`).
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from mctd.diffusion.windows import PlanWindows
from mctd.errors import choice
from mctd.io import cache_dir
from mctd.tasks import episode_files

# gymnasium's notice that OGBench's cube envs declare float64 Box bounds (cast to float32, harmless),
# raised when their spaces are first checked; it would fill executed notebooks with a machine path.
warnings.filterwarnings("ignore", message=".*precision lowered by casting to float32")

# Per cube count: OGBench's dataset size, our cpu size, the per-episode stacking probability range,
# and the evaluation episode cap (OGBench: 200 / 500 / 1000 / 1000 steps).
CUBES = {
    "single": dict(n=1, episodes=1000, cpu_episodes=300, stacking=(0.0, 0.0), episode_steps=200),
    "double": dict(n=2, episodes=1000, cpu_episodes=300, stacking=(0.0, 0.25), episode_steps=500),
    "triple": dict(n=3, episodes=3000, cpu_episodes=600, stacking=(0.05, 0.35), episode_steps=1000),
    "quadruple": dict(n=4, episodes=5000, cpu_episodes=800, stacking=(0.1, 0.5), episode_steps=1000),
}
SIZES = ("paper", "cpu")
EPISODE_LENGTH = 1001
ORACLE_NOISE, ORACLE_SMOOTHING = 0.1, 0.5
PROPRIO_DIMS, CUBE_DIMS = 19, 9     # observation: 19 arm dims, then 9 per cube (position first)
KEYS = {"observations": np.float32, "actions": np.float32, "terminals": np.float32,
        "qpos": np.float32, "qvel": np.float32}


def make_env(cubes: str, mode: str, max_episode_steps: int, terminate_at_goal: bool = False):
    """OGBench's `cube-<cubes>-v0` env (`mode`: "data_collection" or "task")."""
    import gymnasium
    import ogbench  # noqa: F401  (registers the OGBench environments)

    if cubes not in CUBES:
        raise choice("cube count", cubes, CUBES)
    return gymnasium.make(f"cube-{cubes}-v0", terminate_at_goal=terminate_at_goal, mode=mode,
                          max_episode_steps=max_episode_steps)


def recipe(cubes: str, size: str = "paper", episodes: int | None = None, episode_length: int = EPISODE_LENGTH,
           seed: int = 0, split: str = "train") -> dict:
    """The full description of one dataset; also its cache key and the checkpoint's provenance.

    size: "paper" (OGBench's episode count) or "cpu"; `episodes` overrides both. The validation
    split has 10 % as many episodes and another seed.
    """
    if cubes not in CUBES:
        raise choice("cube count", cubes, CUBES)
    if size not in SIZES:
        raise choice("dataset size", size, SIZES)
    if split not in ("train", "val"):
        raise choice("split", split, ("train", "val"))
    spec = CUBES[cubes]
    episodes = int(episodes if episodes is not None else spec["episodes" if size == "paper" else "cpu_episodes"])
    if split == "val":
        episodes = max(1, episodes // 10)
    return dict(cubes=cubes, dataset="play", episodes=episodes, episode_length=int(episode_length),
                noise=ORACLE_NOISE, noise_smoothing=ORACLE_SMOOTHING, stacking=list(spec["stacking"]),
                seed=int(seed) + (10_000 if split == "val" else 0), split=split)


def dataset_path(rec: dict, root: Path | None = None) -> Path:
    root = Path(root) if root is not None else cache_dir()
    name = (f"cube-{rec['cubes']}-play-{rec['split']}-e{rec['episodes']}-l{rec['episode_length']}"
            f"-n{rec['noise']:g}-s{rec['seed']}.npz")
    return root / "datasets" / name


def _episode(env, oracle, rec: dict, rng: np.random.Generator) -> dict:
    """One play episode: the oracle moves a random cube to a random target, again and again."""
    # OGBench's env and oracle draw keyframe noise and targets from the global numpy RNG and the
    # env's own RNG: seed both from this chunk's stream.
    np.random.seed(int(rng.integers(2**31)))
    ob, info = env.reset(seed=int(rng.integers(2**31)))
    p_stack = float(rng.uniform(*rec["stacking"]))
    oracle.reset(ob, info)
    n = rec["episode_length"]
    u = env.unwrapped
    out = {"observations": np.zeros((n, ob.shape[0]), np.float32), "actions": np.zeros((n, 5), np.float32),
           "qpos": np.zeros((n, u._data.qpos.size), np.float32), "qvel": np.zeros((n, u._data.qvel.size), np.float32),
           "terminals": np.zeros(n, np.float32)}
    for t in range(n):
        action = np.clip(np.asarray(oracle.select_action(ob, info)), -1.0, 1.0)
        out["observations"][t], out["actions"][t] = ob, action
        ob, _, _, _, info = env.step(action)
        out["qpos"][t], out["qvel"][t] = info["prev_qpos"], info["prev_qvel"]
        if oracle.done:  # OGBench: the oracle restarts from the new target's info; ob and info stay the step's
            oracle.reset(*u.set_new_target(p_stack=p_stack))
    out["terminals"][-1] = 1.0
    return out


def generate(rec: dict, root: Path | None = None, chunk_episodes: int = 10, progress: bool = True) -> Path:
    """Generate the dataset `rec` (see `recipe`) unless it exists; return its path. Resumable."""
    from ogbench.manipspace.oracles.plan.cube_plan import CubePlanOracle

    oracle = {}

    def env_and_oracle():
        env = make_env(rec["cubes"], "data_collection", rec["episode_length"] + 1)
        oracle["plan"] = CubePlanOracle(env=env, noise=rec["noise"], noise_smoothing=rec["noise_smoothing"])
        return env

    return episode_files.generate(dataset_path(rec, root), rec["episodes"], rec["seed"], KEYS, env_and_oracle,
                                  lambda env, rng: _episode(env, oracle["plan"], rec, rng), chunk_episodes, progress)


def observation_dim(cubes: str) -> int:
    return PROPRIO_DIMS + CUBE_DIMS * CUBES[cubes]["n"]


def load(path: Path, rec: dict) -> dict[str, np.ndarray]:
    """Load and check a cube dataset (keys, dtypes, the recipe's shape and cube count)."""
    return episode_files.load(path, KEYS, feature_dims={"observations": observation_dim(rec["cubes"]), "actions": 5},
                              shape=(rec["episodes"], rec["episode_length"]),
                              how_to_make="generate it with mctd.tasks.cube_data.generate")


def load_or_generate(rec: dict, root: Path | None = None, progress: bool = True) -> dict[str, np.ndarray]:
    return load(generate(rec, root, progress=progress), rec)


def cube_positions(observations: np.ndarray, cubes: str) -> np.ndarray:
    """The planned state: every cube's 3-D position (OGBench units, (p - [0.425, 0, 0]) x 10), (..., 3n)."""
    n = CUBES[cubes]["n"]
    idx = np.concatenate([np.arange(3) + PROPRIO_DIMS + CUBE_DIMS * i for i in range(n)])
    return np.asarray(observations)[..., idx]


def plan_dataset(task, size: str = "paper", episodes: int | None = None, seed: int = 0, root: Path | None = None,
                 progress: bool = True, episode_length: int = EPISODE_LENGTH) -> PlanWindows:
    """The task's play dataset (see `recipe`) as windows of cube positions (`PlanDataset`)."""
    rec = recipe(task.cubes, size, episodes=episodes, episode_length=episode_length, seed=seed)
    data = load_or_generate(rec, root, progress=progress)
    return PlanWindows(cube_positions(data["observations"], task.cubes), task.horizon, task.frame_stride,
                       task=task.name, recipe=rec)
