"""Diffusion Forcing baseline (paper Sec. 5.1): one pyramid (causal) denoise at one guidance scale.

Replanning (the paper's setting) is the episode runner's open-loop horizon (50 env steps).
"""
from __future__ import annotations

import torch

from mctd.diffusion.sampling import check_guidance_gradient, sample_plans, scheduling_matrix
from mctd.planners.guidance import goal_guidance
from mctd.planners.base import Planner


class DiffusionForcing(Planner):
    """Args: guidance_scale (paper: 3 medium, 2 other mazes); schedule "pyramid" or "full_sequence";
    guidance_gradient "network" (release) or "x0" (no backward pass; `sampling.GUIDANCE_GRADIENTS`);
    pyramid_slope (`sampling.scheduling_matrix`; None: the model's, release 1); eta (DDIM, release 0)."""

    name = "diffusion_forcing"

    def __init__(self, model, guidance_scale: float = 2.0, schedule: str = "pyramid",
                 guidance_gradient: str = "network", pyramid_slope: int | None = None, eta: float = 0.0):
        super().__init__(model)
        self.guidance_scale, self.schedule = float(guidance_scale), schedule
        self.pyramid_slope = int(model.pyramid_slope if pyramid_slope is None else pyramid_slope)
        scheduling_matrix(schedule, model.plan_tokens, model.schedule.sampling_steps, self.pyramid_slope)  # validates
        self.guidance_gradient = check_guidance_gradient(guidance_gradient)
        self.eta = float(eta)

    def _plan(self, task, start, goal, generator, elapsed):
        guide = goal_guidance(task, self.model, start, goal) if self.guidance_scale else None
        plan = sample_plans(self.model, start, guide, self.guidance_scale, self.schedule, eta=self.eta,
                            generator=generator, guidance_gradient=self.guidance_gradient, pyramid_slope=self.pyramid_slope)
        return dict(plan=plan[0].cpu().numpy())
