"""Bind a task's guidance objective J to a denoiser's normalisation and a start/goal batch."""
from __future__ import annotations

import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.tasks.base import Task


def goal_guidance(task: Task, model: PlanDenoiser, start: torch.Tensor, goal: torch.Tensor,
                  focus: torch.Tensor | None = None):
    """J (a `sampling.Guidance`) for real-unit starts and goals, each (B, D) or one (1, D) for every plan,
    evaluated on the model's device.

    focus (B,) long, one per plan of the denoised batch: the object each plan's J acts on
    (object-wise guidance, `Task.guidance_objects`); None: the task's holistic J.
    """
    real = task.guidance_units == "real"
    s, g = start.float().to(model.device), goal.float().to(model.device)
    s, g = (s, g) if real else (model.normalise(s), model.normalise(g))
    focus = None if focus is None else focus.to(model.device)

    def objective(frames: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        def pick(v):
            return v.expand(len(idx), -1) if v.shape[0] == 1 else v[idx]

        if real:
            frames = model.unnormalise(frames)

        if focus is None:
            return task.guidance_objective(frames, pick(s), pick(g))
        return task.guidance_objective(frames, pick(s), pick(g), focus=focus[idx])

    return objective
