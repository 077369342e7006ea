"""What one search's meta-actions aim at (paper Sec. 3.2; object-wise: Sec. 5.3).

A meta-action is (object or None, guidance scale, target index): a child denoises its parent's
plan with that scale, guided toward the goal (target 0) or, with `legal_moves`, one object toward
its move's target. `SearchTargets` binds a planner's meta-action set to one search's task, start
and goal, so MCTD's four phases only ask it for the guidance J of a batch of children, a child's
finished plan, its reward r(x) and whether it solves the search.
"""
from __future__ import annotations

import numpy as np
import torch

from mctd.planners.guidance import goal_guidance


class SearchTargets:
    """The meta-actions of one search and their targets.

    Holistic (the point maze): one J toward the goal per guidance scale. Object-wise (cubes): J on
    one object per meta-action; with `hold_others` a child's plan moves that object alone and
    bringing it to its target solves the search; with `legal_moves` the targets are the task's
    moves that can complete now (drawn once per search, before the tree grows).
    """

    def __init__(self, planner, task, start: torch.Tensor, goal: torch.Tensor, generator):
        self.task, self.model = task, planner.model
        self.start, self.goal = start, goal
        self.start_np, self.goal_np = start[0].numpy(), goal[0].numpy()
        self.hold_others = planner.hold_others
        self.object_wise = planner.object_wise
        self.context = self.model.start_token(start)
        moves = task.legal_moves(self.start_np, self.goal_np, generator) if planner.legal_moves else []
        self.actions = planner.meta_actions(task, tuple(obj for obj, _ in moves))
        self.targets_np = [self.goal_np] + [g for _, g in moves]     # per meta-action target index
        self.targets = torch.tensor(np.stack(self.targets_np), dtype=goal.dtype)

    def scales(self, actions: list[int]) -> torch.Tensor:
        return torch.tensor([self.actions[a][1] for a in actions])

    def guidance(self, actions: list[int]):
        """J for a batch of children (one meta-action each), or None if none of them is guided."""
        if not bool((self.scales(actions) != 0).any()):
            return None
        focus = torch.tensor([self.actions[a][0] for a in actions]) if self.object_wise else None
        index = torch.tensor([self.actions[a][2] for a in actions])
        goal = self.targets[index] if len(self.targets) > 1 else self.goal
        return goal_guidance(self.task, self.model, self.start, goal, focus)

    def finish(self, plan: np.ndarray, action: int) -> np.ndarray:
        """A child's simulated plan as the search scores it (with hold_others: its object moves alone)."""
        return self.task.object_plan(plan, self.start_np, self.actions[action][0]) if self.hold_others else plan

    def reward(self, plan: np.ndarray, action: int) -> float:
        """r(x) toward the meta-action's target (the goal, or the goal with its object's move done)."""
        return self.task.evaluate_plan(plan, self.start_np, self.targets_np[self.actions[action][2]])

    def reaches(self, plan: np.ndarray, action: int, reward: float) -> bool:
        """The plan reaches the goal (cubes score partial progress too: reward > 0 is not enough),
        or, with hold_others, brings its object to its target."""
        if reward <= 0:
            return False
        if self.task.goal_step(plan, self.start_np, self.goal_np) is not None:
            return True
        obj, _, k = self.actions[action]
        return self.hold_others and self.task.object_goal_step(plan, self.start_np, self.targets_np[k], obj) is not None
