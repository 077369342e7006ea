"""Greedy tree search (paper Sec. 5.6, "Greedy Tree Search" ablation).

The same partial denoising, jumpy simulation and plan evaluator as MCTD, but no tree statistics
and no backtracking: at every depth, `children` candidates continue the current plan, each is
simulated and scored, and only the best is kept. Candidates cycle through the meta-action set and
the root's start from independent noise. DDIM's `eta` (expansion and simulation alike) defaults to
MCTD's, 0 (the release), so the table varies tree statistics alone; deterministic steps make a
parent's candidates past the set's size repeat earlier ones, which are reused, not recomputed (the
paper's near-constant Table 6 across 5-20 children). eta > 0 makes every candidate differ. The
depth is MCTD's: S subplans (`SubplanRows`).
"""
from __future__ import annotations

from mctd.diffusion.sampling import check_guidance_gradient, denoise, initial_noise
from mctd.errors import ConfigError
from mctd.planners.base import Planner
from mctd.planners.guidance import goal_guidance
from mctd.planners.mctd import POINTMAZE_GUIDANCE
from mctd.planners.rows import SubplanRows


class GreedySearch(Planner):
    name = "greedy"
    revision = 2  # 2: S subplans (MCTD's depth) and eta in simulation too; 1 ran the model's rows, eta 0 there

    def __init__(self, model, children: int = 5, guidance_scales=POINTMAZE_GUIDANCE,
                 partial_denoising_steps: int | None = None, jumpy_interval: int = 10, eta: float = 0.0,
                 schedule: str = "pyramid", guidance_gradient: str = "network", pyramid_slope: int | None = None,
                 subplans: int | None = None):
        super().__init__(model)
        if int(children) < 1 or int(jumpy_interval) < 1:
            raise ConfigError(f"children and jumpy_interval must be >= 1, got {children!r}, {jumpy_interval!r}")
        self.guidance_scales = [float(s) for s in guidance_scales]
        if not self.guidance_scales:
            raise ConfigError("guidance_scales is empty; greedy search needs at least one meta-action")
        self.rows = SubplanRows(model, schedule, pyramid_slope, partial_denoising_steps, subplans)
        self.pyramid_slope, self.partial_denoising_steps = self.rows.pyramid_slope, self.rows.partial_denoising_steps
        self.children, self.eta, self.jumpy_interval = int(children), float(eta), int(jumpy_interval)
        self.guidance_gradient = check_guidance_gradient(guidance_gradient)

    def _plan(self, task, start, goal, generator, elapsed):
        r = self.rows
        ctx, guide = self.model.start_token(start), goal_guidance(task, self.model, start, goal)
        start_np, goal_np = start[0].numpy(), goal[0].numpy()
        tokens, best_plan, searches = None, None, 0

        def step(x, lo, hi, scale, stride):
            return denoise(self.model, x, ctx, r.matrix, lo, hi, guide if scale else None, scale, stride,
                           eta=self.eta, generator=generator, guidance_gradient=self.guidance_gradient)

        for depth in range(1, r.max_depth + 1):
            lo, hi = r.rows_of_depth(depth)
            scored, seen = [], {}  # seen: scale -> (value, tokens, plan) of this parent's deterministic candidates
            for c in range(self.children):
                scale = self.guidance_scales[c % len(self.guidance_scales)]
                if tokens is not None and self.eta == 0 and scale in seen:  # the same candidate again
                    value, x, plan = seen[scale]
                else:
                    x = step(tokens if tokens is not None else initial_noise(self.model, 1, generator), lo, hi, scale, 1)
                    clean = x if hi >= r.last_row else step(x, hi, r.last_row, scale, self.jumpy_interval)
                    plan = self.model.tokens_to_plan(clean)[0].cpu().numpy()
                    value = task.evaluate_plan(plan, start_np, goal_np)
                    seen[scale] = (value, x, plan)
                    searches += 1
                scored.append((value, c, x, plan))
            _, _, tokens, best_plan = max(scored, key=lambda s: (s[0], -s[1]))
        return dict(plan=best_plan, searches=searches)
