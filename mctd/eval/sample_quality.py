"""Sample quality of a trained denoiser: how often one denoising pass yields a usable plan.

Unguided: the fraction of plans from the evaluation tasks' starts that are *valid* (every step
between planned frames <= the task's warp threshold, start included, and no wall touched).
Guided: the fraction that are valid *and* reach the goal (a frame within the evaluator's goal
radius). Samples are spread evenly over the task ids; everything is seeded. Each unguided plan that
touches a wall is listed with the frame it touches first and how deep it goes (world units), to
tell a shallow corner cut from a path through a wall.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.diffusion.sampling import sample_plans
from mctd.planners.guidance import goal_guidance
from mctd.tasks.base import Task


SHALLOW_TOUCH = 0.5  # world units (an eighth of a 4-unit cell): a corner cut rather than a path through a wall


@dataclass
class QualityReport:
    task: str
    samples: int
    guidance_scale: float
    valid: float                 # unguided: fraction valid
    wall_free: float             # unguided: fraction never touching a wall
    guided_valid: float          # guided: fraction valid
    guided_reach: float          # guided: fraction valid and reaching the goal
    mean_step: float             # unguided: mean step between planned frames
    median_start_jump: float     # unguided: median distance from the start to the first frame
    start_warp: float = 0.0      # unguided: fraction whose step from the start to frame 0 warps
    boundary_warp: float = 0.0   # ... that warp between two tokens (last frame of one, first of the next)
    inside_warp: float = 0.0     # ... that warp between two frames of one token
    per_task: dict = field(default_factory=dict)  # task id -> {"samples", "valid", "wall_free", "guided_reach"}
    shallow_touch: float = 0.0   # unguided: fraction touching a wall but less than SHALLOW_TOUCH deep
    wall_touches: list = field(default_factory=list)  # unguided, per plan touching a wall: {"sample", "task_id",
                                                      # "frame" (first one entered touching), "depth", "cell"}


def warp_locations(plans: np.ndarray, starts: np.ndarray, threshold: float, frame_stack: int) -> dict:
    """Where plans warp, per plan (0/1): a step > threshold from the start, at a token boundary, or
    inside a token (a plan may count in several). Frame stacking (Appendix, "Diffusion Forcing")
    makes the frames of one token one network output; boundaries join two outputs."""
    points = np.concatenate([starts[:, None, :], plans], axis=1)
    warp = np.linalg.norm(np.diff(points, axis=1), axis=-1) > threshold   # warp[:, i]: into frame i
    frame = np.arange(plans.shape[1])
    boundary = (frame % frame_stack == 0) & (frame > 0)
    return dict(start_warp=warp[:, 0].astype(float), boundary_warp=warp[:, boundary].any(1).astype(float),
                inside_warp=warp[:, (frame % frame_stack) != 0].any(1).astype(float))


def sample_task_ids(task: Task, samples: int) -> np.ndarray:
    """The evaluation task id of each sample: the ids in turn, so each gets samples / len(ids)."""
    return np.array(task.task_ids)[np.arange(samples) % len(task.task_ids)]


def per_task(ids: np.ndarray, outcomes: dict) -> dict:
    """The mean of each 0/1 outcome over the samples of each task id (str keys: JSON objects)."""
    return {str(int(i)): dict(samples=int((ids == i).sum()),
                              **{k: float(np.mean(np.asarray(v)[ids == i])) for k, v in outcomes.items()})
            for i in np.unique(ids)}


def starts_goals(task: Task, ids: np.ndarray):
    """The start and goal of each sample's task id (`sample_task_ids`), as float32 tensors."""
    pairs = [task.task_start_goal(int(i)) for i in ids]
    return (torch.tensor(np.array([p[0] for p in pairs]), dtype=torch.float32),
            torch.tensor(np.array([p[1] for p in pairs]), dtype=torch.float32))


def measure(task: Task, model: PlanDenoiser, samples: int = 100, guidance_scale: float = 1.0,
            seed: int = 0, batch: int = 50, pyramid_slope: int | None = None,
            eta: float = 0.0) -> tuple[QualityReport, dict]:
    """Draw `samples` unguided and `samples` guided plans (each with the schedule the model was
    trained for; a pyramid with `pyramid_slope`, None: the model's; DDIM `eta`, release 0); return
    the report and the plans."""
    ids = sample_task_ids(task, samples)
    start, goal = starts_goals(task, ids)
    plans = {"start": start.numpy(), "goal": goal.numpy()}
    for name, scale in (("unguided", 0.0), ("guided", guidance_scale)):
        gen = torch.Generator().manual_seed(seed)
        out = []
        for i in range(0, samples, batch):
            s, g = start[i:i + batch], goal[i:i + batch]
            guide = goal_guidance(task, model, s, g) if scale else None
            out.append(sample_plans(model, s, guide, scale, model.native_schedule, eta=eta, generator=gen,
                                    pyramid_slope=pyramid_slope))
        plans[name] = torch.cat(out).cpu().numpy()
    st = plans["start"]
    u, gd = plans["unguided"], plans["guided"]
    valid = [task.plan_is_valid(p, s) for p, s in zip(u, st)]
    touches = [task.geometry.wall_touch(np.concatenate([s[None], p])) for p, s in zip(u, st)]
    wall_free = [t is None for t in touches]
    shallow = [t is not None and t["depth"] < SHALLOW_TOUCH for t in touches]
    g_valid = [task.plan_is_valid(p, s) for p, s in zip(gd, st)]
    g_reach = [v and task.goal_step(p, s, g) is not None for v, p, s, g in zip(g_valid, gd, st, plans["goal"])]
    steps = np.linalg.norm(np.diff(u, axis=1), axis=-1)
    warps = warp_locations(u, st, task.warp_threshold, model.frame_stack)
    report = QualityReport(task=task.name, samples=samples, guidance_scale=guidance_scale,
                           valid=float(np.mean(valid)), wall_free=float(np.mean(wall_free)),
                           guided_valid=float(np.mean(g_valid)), guided_reach=float(np.mean(g_reach)),
                           mean_step=float(steps.mean()),
                           median_start_jump=float(np.median(np.linalg.norm(u[:, 0] - st, axis=-1))),
                           **{k: float(v.mean()) for k, v in warps.items()},
                           shallow_touch=float(np.mean(shallow)),
                           per_task=per_task(ids,
                                             dict(valid=valid, wall_free=wall_free, guided_reach=g_reach)),
                           wall_touches=[dict(sample=n, task_id=int(ids[n]), frame=t["segment"], depth=t["depth"],
                                              cell=t["cell"]) for n, t in enumerate(touches) if t is not None])
    for key, outcome in (("valid", valid), ("wall_free", wall_free), ("shallow_touch", shallow),
                         ("guided_valid", g_valid), ("guided_reach", g_reach)):
        plans[key] = np.array(outcome, dtype=float)
    plans.update(warps)
    return report, plans
