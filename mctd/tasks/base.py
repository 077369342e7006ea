"""The interface between tasks and planners (paper Sec. 3; Appendix "Additional performer").

A planner plans in a task's *planned state* space (point maze: the (x, y) position) and never
touches the simulator; the task turns observations into planned states, scores plans, supplies
the guidance objective whose scales are the meta-actions (Sec. 3.2), and executes plans with its
own performer (heuristic controller, learned policy or inverse dynamics). Later tasks (cubes,
visual maze, ant maze) implement the same methods.
"""
from __future__ import annotations

import copy
from abc import ABC, abstractmethod

import numpy as np
import torch

from mctd.errors import choice


class Task(ABC):
    """One planning problem family: an environment, its datasets and how plans are judged."""

    name: str
    state_dim: int          # size of one planned state (point maze: 2)
    horizon: int            # env steps one full plan covers (paper: 500 medium/large, 1000 giant)
    episode_steps: int      # env steps an evaluation episode may take
    task_ids: tuple         # the evaluation tasks (OGBench: 1..5)

    @abstractmethod
    def make_env(self):
        """A fresh evaluation environment with the paper's modifications applied."""

    @abstractmethod
    def reset(self, env, task_id: int, seed: int):
        """Reset `env` to evaluation task `task_id` (seeded); return (observation, goal state)."""

    @abstractmethod
    def planned_state(self, observation) -> np.ndarray:
        """Map an environment observation to the planned state."""

    @abstractmethod
    def guidance_objective(self, x0: torch.Tensor, start: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        """J(x0) per plan (lower is better) on *normalised* plans (batch, frames, state_dim).

        `start` and `goal` (batch, state_dim) are normalised the same way (all three in real
        units for a task whose `guidance_units` is "real").

        Its gradient, scaled by a guidance level, steers denoising (Sec. 3.2 meta-actions).
        Tasks with `guidance_objects` > 0 also take `focus` (B,) long: the object plan b's J acts on.
        """

    @abstractmethod
    def evaluate_plan(self, plan: np.ndarray, start: np.ndarray, goal: np.ndarray) -> float:
        """The plan evaluator r(x) in [0, 1] used by the tree search (Sec. 3.5)."""

    def warps(self, plan: np.ndarray, start: np.ndarray) -> bool:
        """True if the plan jumps impossibly somewhere (the evaluator's "warp"); default never."""
        return False

    guidance_units: str = "normalised"  # what J is handed: "normalised" plans, or "real" units (visual maze: latents its estimator reads)
    guidance_objects: int = 0      # objects J can act on one at a time (cubes: the cube count; 0: holistic only)
    evaluator_settings: tuple = ()  # attributes of the plan evaluator a planner may set (with_evaluator)

    def object_plan(self, plan: np.ndarray, start: np.ndarray, obj: int) -> np.ndarray:
        """The plan with object `obj` moving alone, every other object held at its start
        (object-wise planning; tasks with `guidance_objects` > 0 implement it)."""
        raise NotImplementedError(f"{self.name} has no objects to plan one at a time")

    def object_goal_step(self, plan: np.ndarray, start: np.ndarray, goal: np.ndarray, obj: int) -> int | None:
        """First frame at which a rule-abiding plan brings object `obj`, away from its target at the
        start, to it; else None (object-wise planning's move completed)."""
        raise NotImplementedError(f"{self.name} has no objects to plan one at a time")

    def legal_moves(self, start: np.ndarray, goal: np.ndarray, generator: torch.Generator) -> list:
        """[(object, the move's goal state)]: the one-object moves that can complete from `start`
        (object-wise planning); in a deadlock (objects on each other's targets), moves to temporary
        places, the goal state's entry for that object replaced by the place."""
        raise NotImplementedError(f"{self.name} has no objects to plan one at a time")

    def with_evaluator(self, **settings) -> "Task":
        """A copy of this task whose plan evaluator uses `settings` (e.g. point maze warp_threshold);
        environment, data and performer are shared. Unknown settings are a ConfigError."""
        out = copy.copy(self)
        for key, value in settings.items():
            if key not in self.evaluator_settings:
                raise choice(f"{self.name} evaluator setting", key, self.evaluator_settings)
            setattr(out, key, value)
        return out

    def episode_notes(self, observation) -> dict:
        """What an episode's record keeps about its last observation beside the outcome (ant maze:
        whether the ant lies fallen over); default nothing. Never part of the episode's key."""
        return {}

    def to(self, device) -> "Task":
        """Put what `guidance_objective` computes with on `device` (`mctd.devices`; in place, returns
        self). Most tasks hold no tensors: J is arithmetic on the plan it is handed."""
        return self

    @abstractmethod
    def act(self, observation, plan: np.ndarray, t: int) -> np.ndarray:
        """The performer: the action that follows plan frame `t` from `observation`."""
