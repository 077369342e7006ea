"""What Diffusion-Forcing training reads from a task's offline data: a `PlanDataset`.

Each task builds its own (`mctd.tasks.get_dataset`); training never knows which task it is. Point
maze serves `PlanWindows` over its episode arrays; cubes, ant maze and the visual maze implement
the same interface over theirs.
"""
from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class PlanDataset(ABC):
    """Windows of normalised trajectories: a start state followed by the frames of one plan."""

    task: str | None      # the task a model trained on it plans (config.json `task`)
    recipe: dict | None   # how the data was made (config.json data.recipe: provenance, cache key)
    horizon: int          # env steps one plan covers
    frame_stride: int     # env steps between planned frames
    frames: int           # planned frames per window (horizon / frame_stride)
    mean: np.ndarray      # (state_dim,) normalisation statistics of the planned states
    std: np.ndarray

    @property
    def state_dim(self) -> int:
        """Values per planned state."""
        return int(np.asarray(self.mean).size)

    @abstractmethod
    def sample(self, rng: np.random.Generator, batch_size: int) -> np.ndarray:
        """`batch_size` random normalised windows (B, 1 + frames, state_dim); frame 0 is the start."""
