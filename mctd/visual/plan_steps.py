"""Do a planning model's one-pass plans move like the data it learnt? (issue 37: measured before any planning)

From dataset starts (each episode's first latent), one unguided one-pass plan each, seeded, read
through the position estimator: the step between planned frames (`frame_stride` env steps apart)
against the same episodes' own steps at that stride. A model that learnt its latent plans moves like
the data; one that did not leaps, and the evaluator calls its plans warps (a step over
`warp_threshold`), so no search finds an acceptable plan.
"""
from __future__ import annotations

import numpy as np
import torch

from mctd.diffusion.sampling import sample_plans


def steps(positions: np.ndarray) -> np.ndarray:
    """Distances between consecutive positions (E, T, 2) -> (E, T - 1)."""
    return np.linalg.norm(np.diff(positions, axis=-2), axis=-1)


def step_summary(s: np.ndarray, warp_threshold: float) -> dict:
    """Median, 95th percentile and largest step (E, T - 1), the first step's median, and the share of
    rows with a step over `warp_threshold`."""
    return dict(step_median=float(np.median(s)), step_p95=float(np.percentile(s, 95)), step_largest=float(s.max()),
                first_step_median=float(np.median(s[:, 0])), warping=float((s > warp_threshold).any(1).mean()))


def plan_step_report(model, task, z: np.ndarray, seed: int = 0) -> dict[str, dict]:
    """{"data": ..., "plans": ...} step summaries (`step_summary`, estimated positions) of latent episodes
    `z` (E, T, latent) at the model's stride over one plan's span, and of one unguided one-pass plan
    from each episode's first latent (sampled as the model samples: its native schedule, seeded)."""
    z = np.asarray(z)[:, ::model.frame_stride][:, :model.plan_frames + 1]
    if z.shape[1] < model.plan_frames + 1:
        raise ValueError(f"episodes of {z.shape[1]} frames at stride {model.frame_stride} are shorter than a plan "
                         f"({model.plan_frames} frames) and its start")
    plans = sample_plans(model, torch.tensor(z[:, 0], dtype=torch.float32), None, 0.0, model.native_schedule,
                         generator=torch.Generator().manual_seed(seed)).cpu().numpy()
    planned = np.concatenate([z[:, :1], plans], 1)
    return {name: step_summary(steps(task.estimate(x)), task.warp_threshold) for name, x in (("data", z), ("plans", planned))}
