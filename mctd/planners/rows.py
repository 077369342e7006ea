"""The scheduling matrix cut into subplans: which rows each depth of a search tree denoises (Sec. 3.1).

A plan goes from noise (row 0) to clean (the last row) in S expansions ("subplans"), each advancing
`partial_denoising_steps` rows; a node at depth d holds the plan at row min(d x rows, last row).
MCTD and greedy tree search share this bookkeeping.
"""
from __future__ import annotations

from mctd.diffusion.sampling import SCHEDULES, scheduling_matrix
from mctd.errors import ConfigError, choice


def depth_overrides(overrides: dict) -> dict:
    """Planner overrides with S dropped (None) where rows per expansion are given without it: the
    rows then set the depth, not a default S."""
    if overrides.get("partial_denoising_steps") is not None and "subplans" not in overrides:
        return dict(overrides, subplans=None)
    return dict(overrides)


class SubplanRows:
    """Args:
        model: the PlanDenoiser (its plan tokens, sampling steps, and defaults for the two below).
        schedule: "pyramid" (causal) or "full_sequence" (every token at one level).
        pyramid_slope: levels between adjacent tokens (None: the model's; release 1).
        partial_denoising_steps: rows per expansion (None: the model's, unless `subplans` is given).
        subplans: the paper's S, expansions from noise to clean = the tree's depth; sets
            partial_denoising_steps = ceil(last row / S). Give it or partial_denoising_steps.
    """

    def __init__(self, model, schedule: str = "pyramid", pyramid_slope: int | None = None,
                 partial_denoising_steps: int | None = None, subplans: int | None = None):
        if schedule not in SCHEDULES:
            raise choice("schedule", schedule, SCHEDULES)
        self.schedule = schedule
        self.pyramid_slope = int(model.pyramid_slope if pyramid_slope is None else pyramid_slope)
        self.matrix = scheduling_matrix(schedule, model.plan_tokens, model.schedule.sampling_steps, self.pyramid_slope)
        self.last_row = self.matrix.shape[0] - 1
        if subplans is not None:
            if partial_denoising_steps is not None:
                raise ConfigError(f"give subplans ({subplans!r}) or partial_denoising_steps "
                                  f"({partial_denoising_steps!r}), not both")
            if int(subplans) < 1:
                raise ConfigError(f"subplans must be >= 1, got {subplans!r}")
            partial_denoising_steps = max(1, -(-self.last_row // int(subplans)))
        if partial_denoising_steps is None:
            partial_denoising_steps = model.partial_denoising_steps
        if int(partial_denoising_steps) < 1:
            raise ConfigError(f"partial_denoising_steps must be >= 1, got {partial_denoising_steps!r}")
        self.partial_denoising_steps = int(partial_denoising_steps)

    @property
    def max_depth(self) -> int:
        """Depth of terminal nodes: ceil(last_row / partial_denoising_steps) (release: 5 for 50 tokens)."""
        return -(-self.last_row // self.partial_denoising_steps)

    def rows_of_depth(self, depth: int) -> tuple[int, int]:
        """Schedule rows [from, to] that the expansion creating a depth-`depth` node denoises."""
        lo = (depth - 1) * self.partial_denoising_steps
        return min(lo, self.last_row), min(lo + self.partial_denoising_steps, self.last_row)
