"""Bind a task's guidance objective J to a denoiser's normalisation and a start/goal batch."""
from __future__ import annotations

import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.tasks.base import Task


def goal_guidance(task: Task, model: PlanDenoiser, start: torch.Tensor, goal: torch.Tensor):
    """J (a `sampling.Guidance`) for real-unit starts and goals (B, D), or one (1, D) for every plan."""
    s, g = model.normalise(start.float()), model.normalise(goal.float())

    def objective(frames: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        pick = (lambda v: v.expand(len(idx), -1)) if s.shape[0] == 1 else (lambda v: v[idx])
        return task.guidance_objective(frames, pick(s), pick(g))

    return objective
