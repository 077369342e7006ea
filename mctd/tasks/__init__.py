"""Tasks: environments, datasets, guidance, plan evaluation and the performer that executes plans.

Planners only see the `Task` interface in `base.py`; `get_task(name)` builds one by name, and
`get_dataset(name)` its offline data as the `PlanDataset` training reads.
"""
from __future__ import annotations

from pathlib import Path

from mctd.diffusion.data import PlanDataset
from mctd.errors import ConfigError, choice
from mctd.tasks import antmaze_data, cube_data, pointmaze_data, visual_data
from mctd.tasks.antmaze import AntMaze
from mctd.tasks.base import Task
from mctd.tasks.cubes import Cubes
from mctd.tasks.pointmaze import PointMaze
from mctd.tasks.visual_pointmaze import VISUAL_MAZES, VisualPointMaze

CUBE_TASKS = tuple(f"cube-{c}" for c in cube_data.CUBES)
VISUAL_TASKS = tuple(f"visual-pointmaze-{m}" for m in VISUAL_MAZES)
ANT_TASKS = ("antmaze-medium", "antmaze-large", "antmaze-giant")
TASKS = ("pointmaze-medium", "pointmaze-large", "pointmaze-giant",
         "pointmaze-medium-stitch", "pointmaze-large-stitch") + CUBE_TASKS + VISUAL_TASKS + ANT_TASKS


def get_task(name: str, **kwargs) -> Task:
    """Build the task called `name` (one of TASKS); kwargs go to its constructor."""
    if name not in TASKS:
        raise choice("task", name, TASKS)
    if name in CUBE_TASKS:
        return Cubes(cubes=name.removeprefix("cube-"), **kwargs)
    if name in VISUAL_TASKS:
        return VisualPointMaze(maze=name.removeprefix("visual-pointmaze-"), **kwargs)
    if name in ANT_TASKS:
        return AntMaze(maze=name.removeprefix("antmaze-"), **kwargs)
    maze, _, dataset = name.partition("-")[2].partition("-")
    return PointMaze(maze=maze, dataset=dataset or "navigate", **kwargs)


def get_dataset(name: str, frame_stride: int = 1, episodes: int | None = None, seed: int = 0,
                root: Path | None = None, progress: bool = True, size: str = "paper",
                models_root: Path | None = None, expert=None) -> PlanDataset:
    """Task `name`'s offline dataset (loaded, generated first if missing) as plan windows.

    frame_stride: env steps between planned frames; episodes: dataset size (None: the size `size`
    names); seed: the dataset generator's seed; root: dataset cache root (None:
    `mctd.io.cache_dir()`); size: "paper" (the benchmark's) or, for tasks that have one (cubes),
    "cpu" (`cube_data.CUBES`; point mazes have one size); models_root: a visual task's perception
    models (`VisualPointMaze`; its latents are the VAE's there); expert: an ant task's data source,
    (policy, weights id) (`mctd.expert.evaluation.expert_policy`), which generates it if missing.
    """
    task = get_task(name, frame_stride=frame_stride, **({"models_root": models_root} if name in VISUAL_TASKS else {}))
    if name in CUBE_TASKS:
        return cube_data.plan_dataset(task, size, episodes, seed, root, progress)
    if size not in cube_data.SIZES:
        raise choice("dataset size", size, cube_data.SIZES)
    if name in VISUAL_TASKS:
        return visual_data.plan_dataset(task, episodes, seed, root, progress)
    if name in ANT_TASKS:
        if expert is None:
            raise ConfigError(f"{name}'s data is its expert's: pass expert=(policy, weights id) "
                              f"(mctd.expert.evaluation.expert_policy; the committed one: checkpoints/ant_expert)")
        return antmaze_data.plan_dataset(task, expert, episodes, seed, root, progress)
    return pointmaze_data.plan_dataset(task, episodes, seed, root, progress)
