"""Greedy tree search (paper Sec. 5.6, "Greedy Tree Search" ablation).

The same partial denoising, jumpy simulation and plan evaluator as MCTD, but no tree statistics
and no backtracking: at every depth, `children` candidates continue the current plan, each is
simulated and scored, and only the best is kept. Candidates cycle through the meta-action set; to
make candidates of one parent differ beyond the set's size, their DDIM steps are stochastic
(`eta`, default 1; the root's candidates also start from independent noise).
"""
from __future__ import annotations

import torch

from mctd.errors import ConfigError
from mctd.diffusion.sampling import denoise, initial_noise
from mctd.planners.base import Planner
from mctd.planners.guidance import goal_guidance
from mctd.planners.mctd import MCTD, POINTMAZE_GUIDANCE


class GreedySearch(Planner):
    name = "greedy"

    def __init__(self, model, children: int = 5, guidance_scales=POINTMAZE_GUIDANCE,
                 partial_denoising_steps: int | None = None, jumpy_interval: int = 10, eta: float = 1.0,
                 schedule: str = "pyramid", guidance_gradient: str = "network", pyramid_slope: int | None = None):
        super().__init__(model)
        if int(children) < 1:
            raise ConfigError(f"children must be >= 1, got {children!r}")
        # Reuse MCTD's validation and row bookkeeping (same rows per depth, same matrix).
        self.rows = MCTD(model, guidance_scales, partial_denoising_steps, jumpy_interval, schedule=schedule,
                         guidance_gradient=guidance_gradient, pyramid_slope=pyramid_slope)
        self.children, self.eta, self.pyramid_slope = int(children), float(eta), self.rows.pyramid_slope
        self.partial_denoising_steps = self.rows.partial_denoising_steps

    def _plan(self, task, start, goal, generator):
        r = self.rows
        ctx, guide = self.model.start_token(start), goal_guidance(task, self.model, start, goal)
        start_np, goal_np = start[0].numpy(), goal[0].numpy()
        tokens, best_plan, searches = None, None, 0
        for depth in range(1, r.max_depth + 1):
            lo, hi = r.rows_of_depth(depth)
            scored = []
            for c in range(self.children):
                scale = r.guidance_scales[c % len(r.guidance_scales)]
                x = tokens if tokens is not None else initial_noise(self.model, 1, generator)
                x = denoise(self.model, x, ctx, r.matrix, lo, hi, guide if scale else None, scale,
                            eta=self.eta, generator=generator, guidance_gradient=r.guidance_gradient)
                clean = x if hi >= r.last_row else denoise(self.model, x, ctx, r.matrix, hi, r.last_row,
                                                           guide if scale else None, scale, r.jumpy_interval,
                                                           guidance_gradient=r.guidance_gradient)
                plan = self.model.tokens_to_plan(clean)[0].numpy()
                scored.append((task.evaluate_plan(plan, start_np, goal_np), c, x, plan))
                searches += 1
            _, _, tokens, best_plan = max(scored, key=lambda s: (s[0], -s[1]))
        return dict(plan=best_plan, searches=searches)
