"""How the maze tasks judge plans of (x, y) positions (paper Sec. 3.2 guidance, Sec. 3.5 evaluator).

`PositionPlans` holds the release's guidance objective J, the plan evaluator r(x) and the warp
check on plans whose frames are positions. The point maze plans positions directly; the visual
maze plans latents and judges the positions its estimator reads off them (`VisualPointMaze`).
"""
from __future__ import annotations

import math

import numpy as np
import torch

from mctd.errors import ConfigError

# J's "stay at the start" span in the release: its first 10 frames, dense (one a env step), so 10 env steps.
RELEASE_START_STEPS = 10


def release_start_frames(frame_stride: int) -> int:
    """The planned frames that span the release's RELEASE_START_STEPS env steps at `frame_stride` (2 at 5)."""
    return math.ceil(RELEASE_START_STEPS / int(frame_stride))


class PositionPlans:
    """J, r(x) and warps on position plans (frames (..., >= 2), the first two values x, y).

    Args:
        warp_threshold: largest step between planned frames before the evaluator calls the plan a
            "warp" (release: 1.0 dense, 2.0 sparse; None picks that from `frame_stride`).
        goal_radius: a planned frame within this distance reaches the goal (release: 2.0).
        guidance_start_weight: weight of the "stay at the start" term on the first token (release: 20).
        guidance_tanh_scale: J uses tanh(distance / scale) in normalised units (release: 2).
        start_frames: planned frames pulled to the start by guidance (release: 10 dense frames, 10 env
            steps; None: that span at `frame_stride`, `release_start_frames`, 2 frames on sparse plans).
    """

    guidance_settings = ("start_frames", "guidance_start_weight", "guidance_tanh_scale")  # J's: join the key

    def __init__(self, frame_stride: int = 1, warp_threshold: float | None = None, goal_radius: float = 2.0,
                 guidance_start_weight: float = 20.0, guidance_tanh_scale: float = 2.0, start_frames: int | None = None):
        start_frames = release_start_frames(frame_stride) if start_frames is None else start_frames
        if isinstance(start_frames, bool) or not isinstance(start_frames, int) or start_frames < 1:
            raise ConfigError(f"start_frames must be an int >= 1, got {start_frames!r}")
        self.warp_threshold = warp_threshold if warp_threshold is not None else (1.0 if frame_stride == 1 else 2.0)
        self.goal_radius = goal_radius
        self.guidance_start_weight = guidance_start_weight
        self.guidance_tanh_scale = guidance_tanh_scale
        self.start_frames = start_frames

    def guidance_objective(self, x0, start, goal):
        """Release's J (Appendix "Guidance Function"; paper: sum_i ||x_i - g||) on normalised plans.

        mean_t w_t tanh(||x0_t - target_t|| / scale) * 1000/16: the first `start_frames` frames are
        pulled to the start (w = guidance_start_weight), every later frame to the goal (w = 1),
        so the plan reaches the goal as early as possible. x0: (B, T, 2); start, goal: (B, 2).
        """
        frames = x0.shape[1]
        n_start = min(self.start_frames, frames)
        target = goal[:, None, :].expand(-1, frames, -1).clone()
        target[:, :n_start] = start[:, None, :]
        weight = torch.ones(frames, dtype=x0.dtype, device=x0.device)
        weight[:n_start] = self.guidance_start_weight
        dist = torch.linalg.vector_norm(x0 - target, dim=-1)
        return (weight * torch.tanh(dist / self.guidance_tanh_scale)).mean(dim=-1) * (1000.0 / 16.0)

    def first_warp(self, plan: np.ndarray, start: np.ndarray) -> int | None:
        """Index of the first plan frame reached by a step longer than the warp threshold (0: the step
        from the start to frame 0), or None if the plan never warps."""
        points = np.concatenate([np.asarray(start)[None, :2], np.asarray(plan)[:, :2]], axis=0)
        warped = np.nonzero(np.linalg.norm(np.diff(points, axis=0), axis=-1) > self.warp_threshold)[0]
        return int(warped[0]) if len(warped) else None

    def goal_step(self, plan: np.ndarray, start: np.ndarray, goal: np.ndarray) -> int | None:
        """First frame index reaching the goal before any warp, or None (plan evaluator, Sec. 3.5)."""
        warp = self.first_warp(plan, start)
        limit = len(plan) if warp is None else warp
        near = np.nonzero(np.linalg.norm(plan[:limit, :2] - goal[:2], axis=-1) < self.goal_radius)[0]
        return int(near[0]) if len(near) else None

    def evaluate_plan(self, plan, start, goal) -> float:
        """r(x) = (H - t) / H for the first goal-reaching frame t before any warp, else 0."""
        t = self.goal_step(plan, start, goal)
        return 0.0 if t is None else (len(plan) - t) / len(plan)

    def warps(self, plan, start) -> bool:
        """Some step between planned frames (start included) exceeds warp_threshold."""
        return self.first_warp(plan, start) is not None
