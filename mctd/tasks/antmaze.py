"""OGBench ant maze (paper Sec. 5.2, Table 1's ant rows): the point maze's planning on the ant's (x, y).

As the authors plan it, the planner sees only the ant's position: J, the plan evaluator and warps
are the point maze's (`PositionPlans`), with the point maze's horizons. The 8-joint ant cannot be
driven by a PD controller: a learned performer (`mctd.performer.ant_task.AntPerformer`, attached
by `attach_ant_performer`) follows the plan. Start and goal noise are removed as for the point
maze; success is the env's own `info['success']`; episodes are capped at 1000 steps (giant 1500,
appendix).
"""
from __future__ import annotations

import numpy as np

from mctd.errors import ConfigError, choice
from mctd.tasks.antmaze_data import fallen
from mctd.tasks.pointmaze import MAZES, PointMaze, make_ogbench_env

ANT_EPISODE_STEPS = {"medium": 1000, "large": 1000, "giant": 1500}


class AntMaze(PointMaze):
    """Ant navigation in an OGBench maze, planned on (x, y).

    Args: maze ("medium", "large", "giant"); frame_stride and the evaluator's and J's constants as
    `PointMaze` (J's start span: the release's 10 env steps, `release_start_frames`); performer: what
    turns the plan into joint torques (None until one is attached).
    """

    agent = "ant"

    def __init__(self, maze: str = "medium", frame_stride: int = 1, warp_threshold: float | None = None,
                 goal_radius: float = 2.0, guidance_start_weight: float = 20.0, guidance_tanh_scale: float = 2.0,
                 start_frames: int | None = None, performer=None):
        if maze not in MAZES:
            raise choice("ant maze", maze, MAZES)
        super().__init__(maze, "navigate", frame_stride, warp_threshold, goal_radius, guidance_start_weight,
                         guidance_tanh_scale, start_frames)
        self.name = f"antmaze-{maze}"
        self.episode_steps = ANT_EPISODE_STEPS[maze]
        self.performer = performer

    def make_env(self):
        return make_ogbench_env(self.maze, noise=False, max_episode_steps=self.episode_steps, terminate_at_goal=True,
                                agent="ant")

    def reset(self, env, task_id: int, seed: int):
        obs, goal = super().reset(env, task_id, seed)
        if self.performer is not None:
            self.performer.reset(seed)
        return obs, goal

    def act(self, observation, plan, t):
        """The performer's action for plan step t (`mctd.performer.ant_task.AntPerformer.act`)."""
        if self.performer is None:
            raise ConfigError(f"{self.name} needs a performer to execute plans (mctd.performer.ant_task)")
        return self.performer.act(np.asarray(observation, dtype=np.float64), plan, t)

    def episode_notes(self, observation) -> dict:
        """Whether the ant ended the episode fallen over (torso below FALLEN_HEIGHT: nothing rights it)."""
        return dict(fallen=bool(fallen(observation)))
