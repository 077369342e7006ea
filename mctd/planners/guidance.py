"""Bind a task's guidance objective J to a denoiser's normalisation and a start/goal batch."""
from __future__ import annotations

import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.tasks.base import Task


def goal_guidance(task: Task, model: PlanDenoiser, start: torch.Tensor, goal: torch.Tensor):
    """J on normalised plan frames (B, F, D) for real-unit starts and goals (B, D)."""
    s, g = model.normalise(start.float()), model.normalise(goal.float())
    return lambda frames: task.guidance_objective(frames, s.expand(frames.shape[0], -1), g.expand(frames.shape[0], -1))
