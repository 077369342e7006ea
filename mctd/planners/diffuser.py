"""Diffuser baselines (paper Sec. 5.1, Appendix "Baselines"), on Diffuser's temporal U-Net.

- Diffuser: one full-sequence denoising pass (all frames share a noise level) with the same
  distance-to-goal guidance as MCTD (scale 0.1, paper), the start inpainted as the context token.
- Diffuser-Random Search ("Sample-Score-Rank", D-MPC): `samples` plans in parallel batches, each
  with a guidance scale drawn uniformly from {0.01, 0.05, 0.1, 0.2, 0.3} (paper), ranked by MCTD's
  plan evaluator; ties keep the lowest sample index.
- Goal-inpainting Diffuser: no guidance; the plan's final state is held at the goal.
Replanning variants are the episode runner's open-loop horizon (50). A goal-inpainting replan either
holds the goal at its own last frame, so each replan asks for a full horizon of motion however near
the goal is ("last", Diffuser's inpainting as is), or keeps the arrival time of the episode's first
plan ("kept": from that frame on every frame is held at the goal, so the horizon shrinks as the
episode runs; the paper does not say which).
"""
from __future__ import annotations

import torch

from mctd.errors import ConfigError, choice
from mctd.diffusion.sampling import check_guidance_gradient, sample_plans
from mctd.planners.base import Planner
from mctd.planners.guidance import goal_guidance

RANDOM_SEARCH_SCALES = (0.01, 0.05, 0.1, 0.2, 0.3)
GOAL_FRAMES = ("last", "kept")  # where goal inpainting holds the goal (module docstring)


class Diffuser(Planner):
    """Args: guidance_scale (paper 0.1); samples (1 = Diffuser; > 1 = random search); scale_set
    (random search: per-sample scales drawn from it); goal_inpainting; eta (1 = DDPM-like
    ancestral sampling, Diffuser's sampler; 0 = deterministic DDIM); batch (samples per call);
    sampling_steps (None = the checkpoint's K; more steps = the "more denoising" budget of Sec. 5.5);
    guidance_gradient ("network" or "x0", `sampling.GUIDANCE_GRADIENTS`); goal_frame (GOAL_FRAMES:
    with goal inpainting, "last" holds the goal at every plan's last frame, "kept" from the frame at
    which the episode's first plan arrives)."""

    name = "diffuser"

    def __init__(self, model, guidance_scale: float = 0.1, samples: int = 1, scale_set=None,
                 goal_inpainting: bool = False, eta: float = 1.0, batch: int = 50, sampling_steps: int | None = None,
                 guidance_gradient: str = "network", goal_frame: str = "last"):
        super().__init__(model if sampling_steps is None else model.with_sampling_steps(sampling_steps))
        if int(samples) < 1 or int(batch) < 1:
            raise ConfigError(f"samples and batch must be >= 1, got {samples!r}, {batch!r}")
        self.guidance_scale, self.samples, self.batch = float(guidance_scale), int(samples), int(batch)
        self.scale_set = [float(s) for s in scale_set] if scale_set else None
        self.goal_inpainting, self.eta = bool(goal_inpainting), float(eta)
        self.guidance_gradient = check_guidance_gradient(guidance_gradient)
        if goal_frame not in GOAL_FRAMES:
            raise choice("goal_frame", goal_frame, GOAL_FRAMES)
        if goal_frame == "kept" and not self.goal_inpainting:
            raise ConfigError("goal_frame 'kept' needs goal_inpainting (it says where the inpainted goal is held)")
        self.goal_frame = goal_frame

    def goal_hold_from(self, elapsed: int) -> int:
        """The first plan frame held at the goal after `elapsed` env steps (-1: the last frame only).
        Plan frame i is frame_stride * (i + 1) steps after the plan's start, so the first plan's
        arrival, frame F - 1, lies elapsed / frame_stride frames earlier in a later plan. Once that
        arrival has passed (episodes run longer than a horizon), every frame is the goal: the
        controller then heads straight for it."""
        if self.goal_frame == "last":
            return -1
        return max(0, self.model.plan_frames - 1 - round(elapsed / self.model.frame_stride))

    def _plan(self, task, start, goal, generator, elapsed):
        if self.scale_set:
            pick = torch.randint(len(self.scale_set), (self.samples,), generator=generator)
            scales = torch.tensor(self.scale_set)[pick]
        else:
            scales = torch.full((self.samples,), 0.0 if self.goal_inpainting else self.guidance_scale)
        guide = goal_guidance(task, self.model, start, goal)
        inpaint_goal, hold_from = (goal, self.goal_hold_from(elapsed)) if self.goal_inpainting else (None, -1)
        plans = []
        for i in range(0, self.samples, self.batch):
            sc = scales[i:i + self.batch]
            n = len(sc)
            plans.append(sample_plans(self.model, start.expand(n, -1), guide if bool((sc != 0).any()) else None,
                                      sc, "full_sequence", eta=self.eta, generator=generator,
                                      inpaint_goal=inpaint_goal, guidance_gradient=self.guidance_gradient,
                                      inpaint_from=hold_from))
        plans = torch.cat(plans).cpu().numpy()
        s, g = start[0].numpy(), goal[0].numpy()
        values = [task.evaluate_plan(p, s, g) for p in plans]
        best = max(range(len(plans)), key=lambda k: (values[k], -k))
        return dict(plan=plans[best], searches=self.samples, info=dict(values=values, scales=scales.tolist()))
