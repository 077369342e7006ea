"""OGBench point maze (paper Sec. 5.2, Appendix "Maze Navigation"): env, guidance, evaluator, controller.

Paper modifications of OGBench: start and goal noise removed, velocity added to the observation
(the point env zeroes qvel every step, so velocity is the position difference of the last step).
Success is the env's own `info['success']` (within 1.0 of the goal).
"""
from __future__ import annotations

from functools import cached_property

import numpy as np

from mctd.errors import choice
from mctd.tasks.base import Task
from mctd.tasks.maze_geometry import MazeGeometry
from mctd.tasks.maze_plans import PositionPlans

# Per maze: plan horizon in env steps (release: 500 medium/large, 1000 giant) and the OGBench
# `navigate` dataset size (episodes x steps); stitch datasets are 5000 x 201 for every maze.
MAZES = {
    "medium": dict(horizon=500, episodes=1000, episode_length=1001),
    "large": dict(horizon=500, episodes=1000, episode_length=1001),
    "giant": dict(horizon=1000, episodes=500, episode_length=2001),
}
DATASETS = ("navigate", "stitch")
# Stitch: short 4-cell hops; plans span 100 env steps, shorter than the episodes (paper appendix
# "Short-Horizon (Stitch) Results": a 100-step horizon against 200+ steps needed), so planners replan.
STITCH = dict(episodes=5000, episode_length=201, horizon=100)
EPISODE_STEPS = 1000        # OGBench evaluation episode cap, every maze size
ENV_STEP_SCALE = 0.2        # the point env moves qpos += 0.2 * action


AGENTS = ("point", "ant")  # OGBench's locomotion mazes share their maps and tasks: <agent>maze-<maze>-v0


def make_ogbench_env(maze: str, *, noise: bool, max_episode_steps: int, terminate_at_goal: bool, agent: str = "point",
                     **kwargs):
    """Build OGBench's `<agent>maze-<maze>-v0`; `noise=False` removes start/goal noise (paper);
    `kwargs` go to the env (e.g. ob_type="pixels", width=64, height=64)."""
    import gymnasium
    import ogbench  # noqa: F401  (registers the OGBench environments)

    if maze not in MAZES:
        raise choice("maze", maze, MAZES)
    if agent not in AGENTS:
        raise choice("maze agent", agent, AGENTS)
    env = gymnasium.make(f"{agent}maze-{maze}-v0", terminate_at_goal=terminate_at_goal,
                         max_episode_steps=max_episode_steps, add_noise_to_goal=noise, **kwargs)
    if not noise:
        env.unwrapped._noise = 0.0
    return env


class VelocityObservation:
    """Wraps the OGBench point env so observations are (x, y, vx, vy), v = last position change."""

    def __init__(self, env):
        self.env = env
        self._prev = None

    def __getattr__(self, name):
        return getattr(self.env, name)

    def _obs(self, xy):
        xy = np.asarray(xy, dtype=np.float64)
        vel = xy - self._prev
        self._prev = xy
        return np.concatenate([xy, vel])

    def reset(self, **kwargs):
        ob, info = self.env.reset(**kwargs)
        self._prev = np.asarray(ob, dtype=np.float64)
        return self._obs(ob), info

    def step(self, action):
        ob, reward, terminated, truncated, info = self.env.step(action)
        return self._obs(ob), reward, terminated, truncated, info


class PointMaze(PositionPlans, Task):
    """Point-mass navigation in an OGBench maze.

    Args:
        maze: "medium", "large" or "giant".
        dataset: "navigate" (long episodes) or "stitch" (short 4-cell hops).
        frame_stride: env steps between consecutive planned frames (1 dense; Fast-MCTD sparse: 5).
        warp_threshold, goal_radius, guidance_start_weight, guidance_tanh_scale, start_frames: the
            evaluator's and J's constants (`PositionPlans`; J's start span: the release's 10 env steps,
            2 frames on sparse plans, unless set).
        controller_kp, controller_kd: the heuristic PD controller's gains (Diffuser: 12.5, 1.2).
    """

    state_dim = 2
    task_ids = (1, 2, 3, 4, 5)
    episode_steps = EPISODE_STEPS
    agent = "point"
    evaluator_settings = ("warp_threshold", "goal_radius")

    def __init__(self, maze: str = "medium", dataset: str = "navigate", frame_stride: int = 1,
                 warp_threshold: float | None = None, goal_radius: float = 2.0,
                 guidance_start_weight: float = 20.0, guidance_tanh_scale: float = 2.0,
                 start_frames: int | None = None, controller_kp: float = 12.5, controller_kd: float = 1.2):
        if maze not in MAZES:
            raise choice("maze", maze, MAZES)
        if dataset not in DATASETS:
            raise choice("dataset", dataset, DATASETS)
        if int(frame_stride) < 1:
            raise ValueError(f"frame_stride must be >= 1, got {frame_stride!r}")
        self.maze, self.dataset, self.frame_stride = maze, dataset, int(frame_stride)
        self.name = f"pointmaze-{maze}" + ("" if dataset == "navigate" else "-stitch")
        self.horizon = STITCH["horizon"] if dataset == "stitch" else MAZES[maze]["horizon"]
        PositionPlans.__init__(self, self.frame_stride, warp_threshold, goal_radius, guidance_start_weight,
                               guidance_tanh_scale, start_frames)
        self.kp, self.kd = controller_kp, controller_kd

    # ----- environment -------------------------------------------------------------------------
    def make_env(self):
        env = make_ogbench_env(self.maze, noise=False, max_episode_steps=self.episode_steps,
                               terminate_at_goal=True)
        return VelocityObservation(env)

    @cached_property
    def geometry(self) -> MazeGeometry:
        env = make_ogbench_env(self.maze, noise=False, max_episode_steps=10, terminate_at_goal=False, agent=self.agent)
        geometry = MazeGeometry(np.array(env.unwrapped.maze_map, dtype=int),
                                unit=float(env.unwrapped._maze_unit), offset=float(env.unwrapped._offset_x))
        self._task_infos = [dict(init_ij=t["init_ij"], goal_ij=t["goal_ij"]) for t in env.unwrapped.task_infos]
        env.close()
        return geometry

    def task_start_goal(self, task_id: int) -> tuple[np.ndarray, np.ndarray]:
        """Noise-free start and goal positions of OGBench evaluation task `task_id` (1..5)."""
        if task_id not in self.task_ids:
            raise choice("task id", task_id, self.task_ids)
        g = self.geometry
        info = self._task_infos[task_id - 1]
        return g.ij_to_xy(info["init_ij"]), g.ij_to_xy(info["goal_ij"])

    def reset(self, env, task_id: int, seed: int):
        if task_id not in self.task_ids:
            raise choice("task id", task_id, self.task_ids)
        np.random.seed(seed)  # OGBench's reset draws its stabilising steps from the global RNG
        env.action_space.seed(seed)
        obs, info = env.reset(seed=seed, options=dict(task_id=task_id))
        return obs, np.asarray(env.unwrapped.cur_goal_xy, dtype=np.float64)

    def planned_state(self, observation) -> np.ndarray:
        return np.asarray(observation[:2], dtype=np.float64)

    # ----- planning (J, the evaluator and warps: PositionPlans) ------------------------------
    def plan_is_valid(self, plan: np.ndarray, start: np.ndarray) -> bool:
        """No warp and no wall touched (walls are known to this check, never to the planner)."""
        if self.warps(plan, start):
            return False
        points = np.concatenate([np.asarray(start)[None, :2], np.asarray(plan)[:, :2]], axis=0)
        return not self.geometry.path_crosses_wall(points)

    # ----- execution ---------------------------------------------------------------------------
    def act(self, observation, plan, t):
        """Heuristic PD controller (Diffuser; Appendix B): track planned frame t // frame_stride.

        a = clip(kp (p - x) + kd (v_hat - v), -1, 1) with v_hat the planned velocity per env step;
        past the plan's end it holds the last point with v_hat = 0.
        """
        x, v = np.asarray(observation[:2]), np.asarray(observation[2:4])
        i = t // self.frame_stride
        if i >= len(plan):
            p, v_hat = plan[-1], np.zeros(2)
        else:
            p = plan[i]
            prev = plan[i - 1] if i > 0 else x
            v_hat = (p - prev) / self.frame_stride if i > 0 else np.zeros(2)
        return np.clip(self.kp * (p - x) + self.kd * (v_hat - v), -1.0, 1.0)
