"""OGBench robot-arm cube manipulation (paper Sec. 5.3, Appendix "Robot Arm Cube Manipulation").

The planner plans cube positions only (3 values per cube, OGBench's units: (p - [0.425, 0, 0]) x 10,
so 1 unit = 10 cm, a cube is 0.4 wide and rests on the table at z = 0.2); the arm is the performer's
(`mctd.performer.cube_task`). Success is the env's own signal: every cube within 0.04 m of its target.

Object-wise guidance (Appendix "Object-Wise Guidance"): `guidance_objects` = the cube count, and a
guidance objective with `focus` = i pulls cube i alone to its goal; MCTD's meta-action is then
(cube, scale). Without `focus` the objective pulls every cube at once (a holistic plan, as single-pass
planners make). The plan evaluator adds the appendix's four rules to the maze evaluator.
"""
from __future__ import annotations

import numpy as np
import torch

from mctd.errors import choice
from mctd.tasks.base import Task
from mctd.tasks.cube_data import CUBES, cube_positions, make_env

TABLE_Z = 0.2       # a cube's centre resting on the table (OGBench units)
CUBE_EDGE = 0.4     # a cube's width, also the height one cube adds to a tower


def on_top(p: np.ndarray, tolerance: float) -> np.ndarray:
    """(n, n) bool for one frame of cube positions (n, 3): [i, j] = cube i rests on cube j."""
    dz = p[:, None, 2] - p[None, :, 2]
    dxy = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=-1)
    out = (np.abs(dz - CUBE_EDGE) < tolerance) & (dxy < CUBE_EDGE / 2 + tolerance)
    np.fill_diagonal(out, False)
    return out


def supported(p: np.ndarray, tolerance: float) -> np.ndarray:
    """(n,) bool for one frame (n, 3): each cube rests on the table or on another cube."""
    return (np.abs(p[:, 2] - TABLE_Z) < tolerance) | on_top(p, tolerance).any(axis=1)


def clashes(p: np.ndarray, tolerance: float) -> np.ndarray:
    """(n, n) bool for one frame (n, 3): [i, j] = cubes i and j overlap (two cubes in one place)."""
    dxy = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=-1)
    dz = np.abs(p[:, None, 2] - p[None, :, 2])
    out = (dxy < CUBE_EDGE - tolerance) & (dz < CUBE_EDGE - tolerance)
    np.fill_diagonal(out, False)
    return out


class Cubes(Task):
    """A robot arm moving 1-4 cubes to target positions (OGBench `cube-<cubes>-play`).

    Args:
        cubes: "single", "double", "triple" or "quadruple".
        frame_stride: env steps between planned frames (cpu recipe: 5, as the maze's sparse plans).
        horizon: env steps one plan covers (None: the paper's 200 single, 500 multi-cube).
        goal_radius: a planned cube within this distance of its target has reached it (units; 0.3 = 3 cm).
        warp_threshold: largest planned move of a cube between frames (units; None: 0.4 per env
            step x frame_stride: in our single-cube play data a cube moves at most 0.6 units in one
            env step, 0.35 at the 99.9th percentile, 1.9 in 5 steps).
        moving_step: a cube "moves" between two frames when it shifts more than this (units; None:
            0.04 per env step x frame_stride; rule "no simultaneous movements": two cubes may not
            move between the same two frames; a resting cube shifts 0.03 in 5 steps at the median).
        support_tolerance: vertical and horizontal slack of the "rests on the table / on a cube" test.
        temporary_range, temporary_clearance: temporary places (`legal_moves`) are drawn on the
            table with x, y ~ U(-range, range), at least `clearance` from every target, every cube and
            each other (the authors' cube code: U(-1, 1), 0.4).
        guidance_start_weight, guidance_tanh_scale, start_frames: the maze guidance J's constants.
        slide_step: ours, not the appendix's: a rule "slide" for a cube that rests (on the table or a
            cube) at both ends of a frame step and shifts more than this across (None: no such rule).
            The play data lifts every cube it moves; a slid cube is a plan the performer can't follow.
        performer: the low-level policy that executes plans (`mctd.performer.cube_task.CubePerformer`); None
            until one is attached (planning and plan scoring need none).
    """

    task_ids = (1, 2, 3, 4, 5)
    evaluator_settings = ("warp_threshold", "goal_radius", "slide_step")

    def __init__(self, cubes: str = "single", frame_stride: int = 5, horizon: int | None = None,
                 goal_radius: float = 0.3, warp_threshold: float | None = None, moving_step: float | None = None,
                 support_tolerance: float = 0.15, guidance_start_weight: float = 20.0,
                 guidance_tanh_scale: float = 2.0, start_frames: int = 2, temporary_range: float = 1.0,
                 temporary_clearance: float = 0.4, slide_step: float | None = None, performer=None):
        if cubes not in CUBES:
            raise choice("cube count", cubes, CUBES)
        if int(frame_stride) < 1:
            raise ValueError(f"frame_stride must be >= 1, got {frame_stride!r}")
        self.cubes, self.n = cubes, CUBES[cubes]["n"]
        self.name = f"cube-{cubes}"
        self.state_dim = 3 * self.n
        self.frame_stride = int(frame_stride)
        self.horizon = int(horizon or (200 if self.n == 1 else 500))
        self.episode_steps = CUBES[cubes]["episode_steps"]
        self.guidance_objects = self.n
        self.goal_radius = float(goal_radius)
        self.warp_threshold = float(warp_threshold if warp_threshold is not None else 0.4 * self.frame_stride)
        self.moving_step = float(moving_step if moving_step is not None else 0.04 * self.frame_stride)
        self.support_tolerance = float(support_tolerance)
        self.guidance_start_weight, self.guidance_tanh_scale = guidance_start_weight, guidance_tanh_scale
        self.start_frames = int(start_frames)
        self.temporary_range, self.temporary_clearance = float(temporary_range), float(temporary_clearance)
        self.slide_step = None if slide_step is None else float(slide_step)
        self.performer = performer

    # ----- environment -------------------------------------------------------------------------
    def make_env(self):
        return make_env(self.cubes, "task", self.episode_steps, terminate_at_goal=True)

    def reset(self, env, task_id: int, seed: int):
        if task_id not in self.task_ids:
            raise choice("task id", task_id, self.task_ids)
        np.random.seed(seed)
        env.action_space.seed(seed)
        obs, info = env.reset(seed=seed, options=dict(task_id=task_id))
        if self.performer is not None:
            self.performer.reset()
        return obs, self.planned_state(info["goal"])

    def planned_state(self, observation) -> np.ndarray:
        return cube_positions(np.asarray(observation, dtype=np.float64), self.cubes)

    def positions(self, states: np.ndarray) -> np.ndarray:
        """(..., 3n) planned states as (..., n, 3) cube positions."""
        states = np.asarray(states)
        return states.reshape(*states.shape[:-1], self.n, 3)

    # ----- planning ----------------------------------------------------------------------------
    def guidance_objective(self, x0, start, goal, focus: torch.Tensor | None = None):
        """The maze J per cube (Appendix "Guidance Function"), on normalised plans (B, T, 3n).

        Per cube: mean_t w_t tanh(||x0_t - target_t|| / scale) * 1000/16 with the first
        `start_frames` frames pulled to the start (w = guidance_start_weight) and later frames to
        the goal (w = 1). focus (B,) long: plan b's J is cube focus[b]'s alone (object-wise
        guidance); None: the mean over cubes (holistic).
        """
        b, frames, _ = x0.shape
        n_start = min(self.start_frames, frames)
        target = goal[:, None, :].expand(-1, frames, -1).clone()
        target[:, :n_start] = start[:, None, :]
        weight = torch.ones(frames, dtype=x0.dtype, device=x0.device)
        weight[:n_start] = self.guidance_start_weight
        dist = torch.linalg.vector_norm((x0 - target).reshape(b, frames, self.n, 3), dim=-1)   # (B, T, n)
        per_cube = (weight[None, :, None] * torch.tanh(dist / self.guidance_tanh_scale)).mean(dim=1) * (1000.0 / 16.0)
        if focus is None:
            return per_cube.mean(dim=-1)
        return per_cube.gather(1, focus.long().reshape(b, 1))[:, 0]

    def _frames(self, plan, start) -> np.ndarray:
        """(1 + T, n, 3) cube positions: the start, then the plan."""
        return self.positions(np.concatenate([np.asarray(start)[None], np.asarray(plan)], axis=0))

    def warps(self, plan, start) -> bool:
        """Some cube jumps farther than warp_threshold between frames (start included)."""
        steps = np.linalg.norm(np.diff(self._frames(plan, start), axis=0), axis=-1)
        return bool((steps > self.warp_threshold).any())

    def moved_cubes(self, plan, start) -> np.ndarray:
        """(n,) bool: cubes the plan moves (some frame farther than goal_radius from its start)."""
        p = self._frames(plan, start)
        return (np.linalg.norm(p - p[:1], axis=-1) > self.goal_radius).any(axis=0)

    def violations(self, plan, start) -> list[str]:
        """The appendix's rules this plan breaks (Appendix "Reward Function"; [] = realistic)."""
        p = self._frames(plan, start)
        out = []
        moving = np.linalg.norm(np.diff(p, axis=0), axis=-1) > self.moving_step          # (T, n)
        if (moving.sum(axis=1) > 1).any():
            out.append("simultaneous movement")
        end = p[-1]
        if not supported(end, self.support_tolerance).all():
            out.append("floating cube")
        if clashes(end, self.support_tolerance).any():
            out.append("collision")
        covered = on_top(p[0], self.support_tolerance).any(axis=0)      # cube j has some cube on top at the start
        if (covered & self.moved_cubes(plan, start)).any():
            out.append("moves a covered cube")
        if self.warps(plan, start):
            out.append("warp")
        if self.slide_step is not None:
            rests = np.stack([supported(f, self.support_tolerance) for f in p])          # (1 + T, n)
            across = np.linalg.norm(np.diff(p[..., :2], axis=0), axis=-1)               # (T, n)
            if (rests[:-1] & rests[1:] & (across > self.slide_step)).any():
                out.append("slide")
        return out

    def at_goal(self, plan, goal) -> np.ndarray:
        """(T, n) bool: each planned cube within goal_radius of its target."""
        return np.linalg.norm(self.positions(plan) - self.positions(goal)[None], axis=-1) < self.goal_radius

    def _all_at_goal(self, plan, goal) -> int | None:
        """First frame with every cube at its target (rules unchecked), else None."""
        done = np.nonzero(self.at_goal(plan, goal).all(axis=1))[0]
        return int(done[0]) if len(done) else None

    def goal_step(self, plan, start, goal) -> int | None:
        """First frame with every cube at its target, in a plan breaking no rule; else None."""
        return None if self.violations(plan, start) else self._all_at_goal(plan, goal)

    def object_plan(self, plan, start, obj: int) -> np.ndarray:
        """The plan moving cube `obj` alone: every other cube's entries overwritten with its start
        position (how the authors' cube code enforces "no simultaneous movements" after planning a
        move; it also removes the token-seam jitter of cubes a plan does not move)."""
        out = self.positions(np.array(plan, dtype=np.float64, copy=True))
        keep = np.arange(self.n) != int(obj)
        out[:, keep] = self.positions(np.asarray(start, dtype=np.float64))[keep]
        return out.reshape(len(out), -1).astype(np.asarray(plan).dtype)

    def object_goal_step(self, plan, start, goal, obj: int) -> int | None:
        """First frame with cube `obj` at its target, in a rule-abiding plan, when it started away
        from it; else None."""
        obj = int(obj)
        if np.linalg.norm(self.positions(start)[obj] - self.positions(goal)[obj]) < self.goal_radius:
            return None
        if self.violations(plan, start):
            return None
        done = np.nonzero(self.at_goal(plan, goal)[:, obj])[0]
        return int(done[0]) if len(done) else None

    def placeable(self, start, goal) -> np.ndarray:
        """(n,) bool: cube i could be put on its target now, the others where they are (the target
        overlaps no other cube and rests on the table or on one)."""
        p, g = self.positions(start), self.positions(goal)
        out = np.zeros(self.n, dtype=bool)
        for i in range(self.n):
            q = p.copy()
            q[i] = g[i]
            out[i] = not clashes(q, self.support_tolerance)[i].any() and supported(q, self.support_tolerance)[i]
        return out

    def legal_moves(self, start, goal, generator: torch.Generator) -> list[tuple[int, np.ndarray]]:
        """The one-cube moves that can complete from `start`, as [(cube, the move's goal state)]:
        each uncovered cube away from its target when that target is free now (`placeable`), with
        the real goal. When there is none (a deadlock: double and triple task 4 are a swap and a
        cycle; or a cube sits where a tower must stand), each uncovered cube sitting on an unplaced
        cube's target to a temporary place on the table instead (the authors' cube code's temporary
        positions), the goal state's entry for it replaced by that place; the places are drawn from
        `generator` only then. [] when there is no such move (every cube at its target; MCTD then
        offers every cube's target move)."""
        p, g = self.positions(start), self.positions(goal)
        away = np.linalg.norm(p - g, axis=-1) >= self.goal_radius
        covered = on_top(p, self.support_tolerance).any(axis=0)
        free = away & ~covered & self.placeable(start, goal)
        if free.any() or not away.any():
            return [(int(i), np.asarray(goal)) for i in np.nonzero(free)[0]]
        out, taken = [], [*g, *p]
        for j in range(self.n):
            sits = any(clashes(np.stack([p[j], g[i]]), self.support_tolerance)[0, 1]   # on cube i's target
                       for i in np.nonzero(away)[0] if i != j)
            if covered[j] or not sits:
                continue
            for _ in range(100):   # rejection sampling, seeded by the search's generator
                xy = (torch.rand(2, generator=generator, dtype=torch.float64).numpy() * 2 - 1) * self.temporary_range
                place = np.array([xy[0], xy[1], TABLE_Z])
                if all(np.linalg.norm(place - t) >= self.temporary_clearance for t in taken):
                    taken.append(place)
                    target = g.copy()
                    target[j] = place
                    out.append((j, target.reshape(-1).astype(np.asarray(goal).dtype)))
                    break
        return out

    def evaluate_plan(self, plan, start, goal) -> float:
        """r(x) in [0, 1]: 0 for a plan breaking a rule; 0.5 + 0.5 (H - t) / H when every cube is at
        its target from frame t on the first time; else 0.5 x the fraction of cubes at their target
        at the plan's end (progress, so the tree prefers plans that place more cubes)."""
        if self.violations(plan, start):
            return 0.0
        t = self._all_at_goal(plan, goal)   # the rules are checked once, above
        if t is not None:
            return 0.5 + 0.5 * (len(plan) - t) / len(plan)
        return 0.5 * float(self.at_goal(plan, goal)[-1].mean())

    # ----- execution ---------------------------------------------------------------------------
    def act(self, observation, plan, t):
        """The performer's action for plan step t (`mctd.performer.cube_task.CubePerformer.act`)."""
        if self.performer is None:
            raise RuntimeError(f"{self.name} has no performer; attach one (Cubes(performer=...)) to execute plans")
        return self.performer.act(observation, plan, t)
