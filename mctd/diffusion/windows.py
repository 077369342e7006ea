"""Plan windows served lazily from episode arrays (no materialised window tensor).

A window starting at env step i of an episode is the start state obs[i] (the context) followed by
`horizon / frame_stride` planned frames obs[i + s], obs[i + 2s], ..., obs[i + horizon] (s = frame
stride; 1 dense, 5 for Fast-MCTD's sparse plans). Every stride-1 start offset is a window (release).
Peak memory stays the dataset's own: a batch is gathered by fancy indexing. This is the
`PlanDataset` of tasks whose data are arrays of planned states (point maze).
"""
from __future__ import annotations

import numpy as np

from mctd.diffusion.data import PlanDataset
from mctd.errors import ConfigError


class PlanWindows(PlanDataset):
    """observations: (episodes, length, state_dim) planned states; mean / std: normalisation
    (default: the data's own); task, recipe: what `PlanDataset` records (None: not a task's data)."""

    def __init__(self, observations: np.ndarray, horizon: int, frame_stride: int = 1,
                 mean: np.ndarray | None = None, std: np.ndarray | None = None,
                 task: str | None = None, recipe: dict | None = None):
        if horizon % frame_stride:
            raise ConfigError(f"horizon = {horizon} is not a multiple of frame_stride = {frame_stride}")
        episodes, length, _ = observations.shape
        if length <= horizon:
            raise ConfigError(f"episodes of {length} steps are too short for a horizon of {horizon}")
        self.obs = observations
        self.task, self.recipe = task, recipe
        self.horizon, self.frame_stride = horizon, frame_stride
        self.frames = horizon // frame_stride
        self.starts_per_episode = length - horizon
        self.mean = observations.reshape(-1, observations.shape[-1]).mean(0) if mean is None else np.asarray(mean)
        self.std = observations.reshape(-1, observations.shape[-1]).std(0) if std is None else np.asarray(std)
        self._offsets = np.arange(0, horizon + 1, frame_stride)

    def __len__(self) -> int:
        return self.obs.shape[0] * self.starts_per_episode

    def batch(self, index: np.ndarray) -> np.ndarray:
        """Normalised windows (B, 1 + frames, D) for flat window indices; frame 0 is the start."""
        ep, start = np.divmod(np.asarray(index), self.starts_per_episode)
        raw = self.obs[ep[:, None], start[:, None] + self._offsets[None, :]]
        return ((raw - self.mean) / self.std).astype(np.float32)

    def sample(self, rng: np.random.Generator, batch_size: int) -> np.ndarray:
        return self.batch(rng.integers(0, len(self), batch_size))
