"""The visual point maze (paper Sec. 5.4, appendix "Visual Pointmaze"): the point maze seen only as
64 x 64 RGB frames from OGBench's top-down camera.

The planner plans VAE latents z (8-d): sampled, z = mu + sigma eps (paper), or their means, as the
perception models' recipe says (`mctd.visual.models.ENCODINGS`). What it is handed is a frame and the goal's latent
(the goal is given as the frame rendered at the goal): no position, no maze map. The guidance J,
the plan evaluator and the warp check are the point maze's (`PositionPlans`), applied to the
positions the estimator reads off latents (the evaluator's on a running median of them: one frame's
estimate can be off by several units, a plan's warp persists); the performer is the inverse dynamics, which holds
its action a_t = f(z_{t-s}, z_t, z_{t+s}) for the s env steps between planned frames. Success is
the env's own `info['success']` (within 1.0 of the goal).
"""
from __future__ import annotations

from functools import cached_property
from pathlib import Path

import numpy as np
import torch

from mctd.errors import ConfigError, choice
from mctd.tasks.base import Task
from mctd.tasks.maze_plans import PositionPlans
from mctd.tasks.pointmaze import EPISODE_STEPS, MAZES, make_ogbench_env
from mctd.tasks.visual_frames import RENDERERS, frame_renderer
from mctd.visual.models import VISUAL_MAZES, VisualModels

# The evaluator's reading of a latent plan, calibrated on held-out navigate trajectories cut as plans
# (experiments/visual_maze/false_warps.py, on the canonical latent means): raw estimates and a 2.5 step
# call 0.0 % of real medium windows and 3.3 % of large ones warping and catch every spliced warp (a
# jump > 3 units); a running median over 3 planned frames (warp_smoothing 3) is within that (0.3 / 3.0 %,
# 98.9 / 99.3 % caught), so the simpler raw reading is the default.
WARP_SMOOTHING = 1
WARP_THRESHOLD = 2.5


def running_median(points: np.ndarray, frames: int) -> np.ndarray:
    """Each row of `points` (T, d) replaced by the median of `frames` consecutive rows: centred on it,
    or at the ends the first / last `frames` rows, so an end row's own stray estimate is outvoted too
    (fewer rows only when T < frames); `frames` 1 returns the points unchanged."""
    n = len(points)
    k = min(int(frames), n)
    first = np.clip(np.arange(n) - int(frames) // 2, 0, n - k)
    return np.stack([np.median(points[i:i + k], axis=0) for i in first])


class FrameObservation:
    """Wraps OGBench's point env so reset and step return the frame of the ball's position (and
    reset's info the goal's frame, `goal_frame`); frames come from `renderer` (`frame_renderer`)."""

    def __init__(self, env, renderer):
        self.env, self.renderer = env, renderer

    def __getattr__(self, name):
        return getattr(self.env, name)

    def _frame(self):
        return self.renderer.render(self.env.unwrapped.get_xy())

    def reset(self, **kwargs):
        _, info = self.env.reset(**kwargs)
        return self._frame(), dict(info, goal_frame=self.renderer.render(self.env.unwrapped.cur_goal_xy))

    def step(self, action):
        _, reward, terminated, truncated, info = self.env.step(action)
        return self._frame(), reward, terminated, truncated, info

    def close(self) -> None:
        self.env.close()
        if hasattr(self.renderer, "close"):
            self.renderer.close()

    def place(self, xy) -> np.ndarray:
        """Move the ball to `xy` (a replay's start) and return its frame."""
        self.env.unwrapped.set_xy(np.asarray(xy, dtype=np.float64))
        return self._frame()


class VisualPointMaze(PositionPlans, Task):
    """Point-mass navigation seen as frames, planned in the VAE's latent space.

    Args:
        maze: "medium" or "large" (the paper's Table 3).
        frame_stride: env steps between planned frames; must be the inverse dynamics' stride.
        renderer: "composite" (the ball composited onto the maze, default) or "mujoco".
        models_root: the folder holding pointmaze-<maze>/ (default: the cpu recipe's,
            checkpoints/visual_cpu/); the VAE, estimator and inverse dynamics load on first use.
        warp_threshold: the evaluator's largest step between planned frames (default WARP_THRESHOLD).
        warp_smoothing: planned frames (start included) in the running median of the estimated
            positions that the evaluator's warp and goal checks read (odd; 1: the raw estimates).
        goal_radius, guidance_start_weight, guidance_tanh_scale: the point maze's evaluator and J
            (`PositionPlans`), on estimated positions.
        start_frames: planned frames J pulls to the start (default: the release's 10 env steps, 2
            frames at stride 5; the point maze's 10 frames are 50 env steps on sparse plans, all that
            Diffusion Forcing and MCTD-Replanning execute before replanning: docs/visual-maze.md).
    """

    task_ids = (1, 2, 3, 4, 5)
    episode_steps = EPISODE_STEPS
    evaluator_settings = ("warp_threshold", "warp_smoothing", "goal_radius")
    evaluator_revision = 2  # 2: the start read as observed, not smoothed with the plan (joins the episode key)
    guidance_units = "real"

    def __init__(self, maze: str = "medium", frame_stride: int = 5, renderer: str = "composite",
                 models_root: Path | None = None, warp_threshold: float = WARP_THRESHOLD,
                 warp_smoothing: int = WARP_SMOOTHING, goal_radius: float = 2.0, guidance_start_weight: float = 20.0, guidance_tanh_scale: float = 2.0, start_frames: int | None = None):
        if maze not in VISUAL_MAZES:
            raise choice("visual maze", maze, VISUAL_MAZES)
        if renderer not in RENDERERS:
            raise choice("renderer", renderer, RENDERERS)
        if int(frame_stride) < 1:
            raise ConfigError(f"frame_stride must be >= 1, got {frame_stride!r}")
        self.warp_smoothing = warp_smoothing
        self.maze, self.frame_stride, self.renderer, self.models_root = maze, int(frame_stride), renderer, models_root
        self.name = f"visual-pointmaze-{maze}"
        self.horizon = MAZES[maze]["horizon"]
        PositionPlans.__init__(self, self.frame_stride, warp_threshold, goal_radius, guidance_start_weight,
                               guidance_tanh_scale, start_frames)
        self._generator = torch.Generator().manual_seed(0)
        self._last = (None, None)      # (frame bytes, its z): one frame is encoded once
        self._previous = self._held = None

    @property
    def warp_smoothing(self) -> int:
        return self._warp_smoothing

    @warp_smoothing.setter
    def warp_smoothing(self, frames) -> None:   # checked here: `with_evaluator` sets it too
        if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1 or frames % 2 == 0:
            raise ConfigError(f"warp_smoothing must be an odd number of frames >= 1, got {frames!r}")
        self._warp_smoothing = int(frames)

    @cached_property
    def models(self) -> VisualModels:
        models = VisualModels.load(self.maze, self.models_root)
        if models.stride != self.frame_stride:
            raise ConfigError(f"{self.name}: plans {self.frame_stride} env steps apart, but the inverse dynamics "
                              f"in {models.directory} was fitted {models.stride} apart")
        return models

    @property
    def state_dim(self) -> int:
        return self.models.vae.config.latent

    # ----- environment -------------------------------------------------------------------------
    def make_env(self, terminate_at_goal: bool = True):
        """The evaluation env seen through frames (`terminate_at_goal=False`: replays that ignore the task's goal)."""
        env = make_ogbench_env(self.maze, noise=False, max_episode_steps=self.episode_steps,
                               terminate_at_goal=terminate_at_goal)
        return FrameObservation(env, frame_renderer(self.maze, self.renderer))

    def reset(self, env, task_id: int, seed: int):
        """The start frame and the goal's latent (the goal is handed over as its frame, encoded)."""
        if task_id not in self.task_ids:
            raise choice("task id", task_id, self.task_ids)
        np.random.seed(seed)  # OGBench's reset draws its stabilising steps from the global RNG
        env.action_space.seed(seed)
        self._generator.manual_seed(seed)
        self._last, self._previous, self._held = (None, None), None, None
        frame, info = env.reset(seed=seed, options=dict(task_id=task_id))
        return frame, self.encode(info["goal_frame"])

    def encode(self, frame: np.ndarray) -> np.ndarray:
        """The latent z of one uint8 frame (64, 64, 3) as the models were fitted on it (`models.encoding`:
        sampled, or its mean); the same frame again gives the same z."""
        frame = np.asarray(frame)
        if frame.dtype != np.uint8 or frame.shape[-1] != 3:
            raise ConfigError(f"{self.name} observes uint8 RGB frames, got {frame.dtype} {frame.shape}")
        key = frame.tobytes()
        if self._last[0] != key:
            with torch.no_grad():
                frames = torch.from_numpy(frame)[None]
                z = (self.models.vae.encode(frames)[0] if self.models.encoding == "mean"
                     else self.models.vae.sample(frames, self._generator))[0]
            self._last = (key, z.numpy().astype(np.float64))
        return self._last[1]

    def planned_state(self, observation) -> np.ndarray:
        return self.encode(observation)

    # ----- planning: the point maze's J and evaluator on estimated positions -------------------
    def to(self, device) -> "VisualPointMaze":
        """The position estimator (J's) on `device`; the VAE and inverse dynamics see one frame a step on the CPU."""
        self.models.estimator.to(device)
        return self

    def estimate(self, z) -> np.ndarray:
        """Estimated (x, y) of latents (..., latent), numpy."""
        est = self.models.estimator
        with torch.no_grad():
            z = torch.as_tensor(np.asarray(z), dtype=torch.float32, device=est.y_mean.device)
            return est(z).cpu().numpy().astype(np.float64)

    def guidance_objective(self, x0, start, goal):
        """The point maze's J on the estimator's positions of real-unit latents (B, T, latent),
        normalised by the training positions' statistics (the estimator's), as a position plan
        would be; gradients flow through the estimator, never into the VAE."""
        est = self.models.estimator

        def normalised_xy(z):
            return (est(z) - est.y_mean) / est.y_std

        return super().guidance_objective(normalised_xy(x0), normalised_xy(start), normalised_xy(goal))

    def plan_positions(self, plan, start) -> tuple[np.ndarray, np.ndarray]:
        """(the plan's positions (T, 2), the start's (2,)) as the evaluator reads them: the plan's
        estimates through the running median over `warp_smoothing` planned frames; the start's own
        estimate as it is (the observed frame: smoothed with the plan's first frames, a plan that
        jumps at once would carry its start along and hide the jump)."""
        return running_median(self.estimate(plan), self.warp_smoothing), self.estimate(start)

    def goal_step(self, plan, start, goal):
        positions, origin = self.plan_positions(plan, start)
        return super().goal_step(positions, origin, self.estimate(goal))

    def warps(self, plan, start) -> bool:
        return super().warps(*self.plan_positions(plan, start))

    # ----- execution ---------------------------------------------------------------------------
    def act(self, observation, plan, t):
        """Inverse dynamics: every s = frame_stride env steps, a = f(z_{t-s}, z_t, plan frame t // s)
        (z_{-s} = z_0, paper's z_{-1} = z_0; past the plan's end its last frame), held for s steps."""
        if t % self.frame_stride == 0 or self._held is None:
            z = self.encode(observation)
            previous = z if self._previous is None else self._previous
            target = np.asarray(plan)[min(t // self.frame_stride, len(plan) - 1)]
            self._held = self.models.dynamics.act(previous, z, target)
            self._previous = z
        return self._held
