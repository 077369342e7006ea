"""The planner interface: a task, the current observation and the goal in; a plan and its cost out.

Planners see the task only through `mctd.tasks.base.Task` and the denoiser only through
`PlanDenoiser`, so every planner runs on every task.
"""
from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.tasks.base import Task


@dataclass
class PlanResult:
    plan: np.ndarray            # (frames, state_dim) real-unit planned states, cut at the goal
    nfe: int                    # denoiser network evaluations spent (one per sample per call)
    seconds: float              # wall-clock planning time
    searches: int = 1           # tree-search iterations (1 for single-shot planners)
    value: float = 0.0          # the plan evaluator's score of the returned plan
    tree: object = None         # the search tree (tree planners), for figures
    info: dict = field(default_factory=dict)


class Planner(ABC):
    """`evaluator`: plan-evaluator settings this planner scores plans with (`Task.with_evaluator`,
    e.g. {"warp_threshold": 1.41}); empty = the task's own (the release's)."""

    name: str
    # Bumped when a change alters the episodes this planner plays for unchanged parameters; past 1 it
    # joins the episodes' keys (`mctd.eval.cells.episode_setting`), so episodes of older code are
    # not taken for new ones.
    revision: int = 1

    def __init__(self, model: PlanDenoiser, evaluator: dict | None = None):
        self.model = model
        self.evaluator = dict(evaluator or {})

    @abstractmethod
    def _plan(self, task: Task, start: torch.Tensor, goal: torch.Tensor, generator: torch.Generator,
              elapsed: int) -> dict:
        """Return dict(plan=(frames, D) ndarray, searches=..., tree=..., info=...)."""

    def plan(self, task: Task, observation, goal, generator: torch.Generator, elapsed: int = 0) -> PlanResult:
        """`elapsed`: the env steps the episode ran before this plan (0 for its first; a replan's time)."""
        if self.evaluator:
            task = task.with_evaluator(**self.evaluator)
        start = torch.tensor(task.planned_state(observation), dtype=torch.float32)[None]
        goal_t = torch.tensor(np.asarray(goal)[:task.state_dim], dtype=torch.float32)[None]
        nfe0, t0 = self.model.nfe, time.perf_counter()
        out = self._plan(task, start, goal_t, generator, int(elapsed))
        seconds = time.perf_counter() - t0
        start_np, goal_np = start[0].numpy(), goal_t[0].numpy()
        value = task.evaluate_plan(out["plan"], start_np, goal_np)
        plan = cut_at_goal(task, out["plan"], start_np, goal_np)
        return PlanResult(plan=plan, nfe=self.model.nfe - nfe0, seconds=seconds, searches=out.get("searches", 1),
                          value=value, tree=out.get("tree"), info=out.get("info", {}))


def cut_at_goal(task: Task, plan: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Release: cut the plan at its first goal-reaching frame and append the goal itself."""
    t = task.goal_step(plan, start, goal)
    if t is None:
        return plan
    return np.concatenate([plan[: t + 1], goal[None, :plan.shape[1]]], axis=0)
