"""Executing a plan of (x, y) positions with the ant (paper Appendix "Value-Learning Policy"; the
authors' ant controller).

The learned policy (`mctd.performer.training.train_ant_performer`) is asked for an action every
env step, given the ant's observation and a goal: the planned position `ahead` env steps beyond
the plan point the ant has reached. The point advances by `ahead` whenever the ant is within
`advance_radius` of the goal (authors: 10 steps, 1.0); past the plan's end the goal is its last
point (the goal itself, which `cut_at_goal` appends). A new plan (replanning) starts at its start.
"""
from __future__ import annotations

import numpy as np
import torch

from mctd.performer.ant_goals import ant_features
from mctd.performer.cube_task import performer_recipe
from mctd.performer.training import ANT_KIND, ant_performer_dir, load_performer
from mctd.tasks.antmaze import AntMaze


class AntPerformer:
    """Follows a plan of (x, y) frames `frame_stride` env steps apart with a DQL `policy`."""

    def __init__(self, policy, frame_stride: int = 1, ahead: int = 10, advance_radius: float = 1.0):
        self.policy, self.frame_stride = policy, int(frame_stride)
        self.ahead_frames = max(1, -(-int(ahead) // self.frame_stride))   # 10 env steps: 2 frames of 5
        self.advance_radius = float(advance_radius)
        self.generator = torch.Generator()
        self._plan, self._point = None, 0

    def reset(self, seed: int = 0) -> None:
        self.generator.manual_seed(seed)
        self._plan, self._point = None, 0

    def goal(self, observation: np.ndarray, plan: np.ndarray) -> np.ndarray:
        """The (x, y) the policy is asked to reach now (advancing the point first if it is reached)."""
        last = len(plan) - 1
        target = np.asarray(plan[min(self._point + self.ahead_frames, last)])[:2]
        while self._point + self.ahead_frames <= last and \
                np.linalg.norm(observation[:2] - target) < self.advance_radius:
            self._point += self.ahead_frames
            target = np.asarray(plan[min(self._point + self.ahead_frames, last)])[:2]
        return target

    def act(self, observation: np.ndarray, plan: np.ndarray, t: int) -> np.ndarray:
        if t == 0 or self._plan is not plan:
            self._plan, self._point = plan, 0
        state = ant_features(observation, self.goal(observation, plan))
        return self.policy.act(torch.from_numpy(state), self.generator).numpy().astype(np.float64)


def ant_performer_missing(task_name: str, preset: str, root=None) -> str | None:
    """'performer_<recipe>/antmaze-<maze>' when the performer an ant task would run with has no checkpoint."""
    directory = ant_performer_dir(performer_recipe(preset), task_name.removeprefix("antmaze-"), root)
    return None if (directory / "config.json").exists() else f"{directory.parent.name}/{directory.name}"


def attach_ant_performer(task: AntMaze, preset: str, root=None) -> tuple[AntMaze, dict]:
    """(task with the ant performer of `preset`'s recipe, the setting it adds to an episode's key)."""
    recipe = performer_recipe(preset)
    policy, config = load_performer(ant_performer_dir(recipe, task.maze, root), ANT_KIND)
    task.performer = AntPerformer(policy, task.frame_stride)
    return task, dict(performer=f"{recipe}/antmaze-{task.maze}", performer_step=config["step"])
