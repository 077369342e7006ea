"""Diffusion Forcing baseline (paper Sec. 5.1): one pyramid (causal) denoise at one guidance scale.

Replanning (the paper's setting) is the episode runner's open-loop horizon (50 env steps).
"""
from __future__ import annotations

import torch

from mctd.diffusion.sampling import sample_plans
from mctd.planners.guidance import goal_guidance
from mctd.planners.base import Planner


class DiffusionForcing(Planner):
    """Args: guidance_scale (paper: 3 medium, 2 other mazes); schedule "pyramid" or "full_sequence"."""

    name = "diffusion_forcing"

    def __init__(self, model, guidance_scale: float = 2.0, schedule: str = "pyramid"):
        super().__init__(model)
        self.guidance_scale, self.schedule = float(guidance_scale), schedule

    def _plan(self, task, start, goal, generator):
        guide = goal_guidance(task, self.model, start, goal) if self.guidance_scale else None
        plan = sample_plans(self.model, start, guide, self.guidance_scale, self.schedule, generator=generator)
        return dict(plan=plan[0].numpy())
