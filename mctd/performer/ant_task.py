"""Executing a plan of (x, y) positions with the ant (paper Appendix "Value-Learning Policy"; the
authors' ant controller).

The learned policy (`mctd.performer.training.train_ant_performer`) is asked for an action every
env step, given the ant's observation and a goal: the planned position `ahead` env steps beyond
the plan point the ant has reached. The point advances by `ahead` whenever the ant is within
`advance_radius` of the goal (authors: 10 steps, 1.0); past the plan's end the goal is its last
point (the goal itself, which `cut_at_goal` appends). A new plan (replanning) starts at its start.
The policy samples its actions (Diffusion-QL); a performer *trial* k draws that noise from its own
seeded stream, so one (task, seed) can be played several times (Appendix: 3 trials, the best reported).
"""
from __future__ import annotations

import numpy as np
import torch

from mctd.errors import ConfigError
from mctd.performer.ant_goals import ant_features
from mctd.performer.cube_task import performer_recipe
from mctd.performer.training import ant_performer_dir, get_ant_performer
from mctd.tasks.antmaze import AntMaze


class AntPerformer:
    """Follows a plan of (x, y) frames `frame_stride` env steps apart with a DQL `policy`."""

    def __init__(self, policy, frame_stride: int = 1, ahead: int = 10, advance_radius: float = 1.0, trial: int = 0):
        self.policy, self.frame_stride, self.trial = policy, int(frame_stride), int(trial)
        self.ahead_frames = max(1, -(-int(ahead) // self.frame_stride))   # 10 env steps: 2 frames of 5
        self.advance_radius = float(advance_radius)
        self.generator = torch.Generator()
        self._plan, self._point = None, 0

    def reset(self, seed: int = 0) -> None:
        self.generator.manual_seed(seed + 1_000_003 * self.trial)   # trial 0: the episode's seed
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


def attach_ant_performer(task: AntMaze, preset: str, root=None, trial: int = 0, train_if_missing: bool = False,
                         expert=None) -> tuple[AntMaze, dict]:
    """(task with the ant performer of `preset`'s recipe playing performer trial `trial`, the setting
    it adds to an episode's key); a missing performer is trained if allowed, on the data of `expert`
    (a callable returning (policy, weights id))."""
    if isinstance(trial, bool) or not isinstance(trial, int) or trial < 0:
        raise ConfigError(f"performer_trial must be an int >= 0, got {trial!r}")
    recipe = performer_recipe(preset)
    policy, config = get_ant_performer(recipe, task.maze, expert, root, train_if_missing)
    task.performer = AntPerformer(policy, task.frame_stride, trial=trial)
    return task, dict(performer=f"{recipe}/antmaze-{task.maze}", performer_step=config["step"], performer_trial=trial)
