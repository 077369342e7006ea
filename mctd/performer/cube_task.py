"""Executing a plan of cube positions with the arm (Appendix "Value-Learning Policy" and "Handling
Redundant Operations in Object-Wise Planning").

A plan is cut into moves, each a run of frames in which one cube moves (`plan_moves`). A move is
executed in three phases:
1. pre-positioning (scripted, `preposition_steps`): the open gripper goes above the cube;
2. following (the learned policy): its goal is the planned cube position `subgoal_ahead` frames
   beyond the plan point the cube has got to (paper: the planned state 10 env steps ahead; the
   point is the one nearest the cube among the next 3 subgoals' frames, and never goes back); the
   move is done when the cube is within `done_radius` of the move's last planned position (or
   after `move_steps` steps);
3. automatic drop (scripted, `drop_steps`): lift and open the gripper.
The last move runs to the plan's last point (the goal, which `cut_at_goal` appends). After it the
arm lifts and opens until the episode ends (the authors' execution). A new
plan (replanning) starts over at its first move, skipping pre-positioning when the gripper already
holds that cube.
"""
from __future__ import annotations

import numpy as np
import torch

from mctd.config import load_preset
from mctd.errors import choice
from mctd.performer.goal_data import cube_slice, features
from mctd.performer.training import get_performer, has_performer
from mctd.tasks.cube_data import CUBES
from mctd.tasks.cubes import supported

EFFECTOR = slice(12, 15)          # observation dims of the effector position (cube units)
GRIPPER = 17                       # gripper closure x 3: ~0 open, 1.2-1.7 closed on a cube (play data)
POSITION_ACTION_SCALE = 0.5        # an action of 1 moves the effector 5 cm = 0.5 units (OGBench's range)


def plan_moves(plan: np.ndarray, start: np.ndarray, n_cubes: int, moving_step: float, min_travel: float,
               max_pause: int = 2, support_tolerance: float = 0.15):
    """[(cube, first frame, last frame)] of the plan's moves, in order.

    Between consecutive frames the cube that shifts most "moves" if it shifts more than
    `moving_step`; moving frames of one cube form one move. A pause of more than `max_pause` still
    frames splits it only when the cube is put down and picked up again (it rests on the table or a
    cube during the pause, `cubes.supported`, and is lifted off after it): two moves, with a drop
    and a pre-positioning between. A pause in the air, or a cube slid in bursts (the cpu planner's
    plans move mostly across token seams), stays one move. Moves whose cube travels less than
    `min_travel` are dropped (noise).
    """
    frames = np.concatenate([np.asarray(start)[None], np.asarray(plan)], axis=0).reshape(-1, n_cubes, 3)
    steps = np.linalg.norm(np.diff(frames, axis=0), axis=-1)            # (T, n)
    runs = []
    for k in range(len(steps)):
        cube = int(steps[k].argmax())
        if steps[k, cube] <= moving_step:
            continue
        if runs and runs[-1][0] == cube and k - runs[-1][2] <= max_pause + 1:
            runs[-1][2] = k
        else:
            runs.append([cube, k, k])

    def rests(lo, hi, cube):  # is the cube on a support in frames lo..hi?
        return [bool(supported(f, support_tolerance)[cube]) for f in frames[lo:hi + 1]]

    moves = []
    for cube, lo, hi in runs:
        if moves and moves[-1][0] == cube:
            put_down = any(rests(moves[-1][2] + 1, lo, cube))
            picked_up = not all(rests(lo + 1, hi + 1, cube))
            if not (put_down and picked_up):
                moves[-1][2] = hi
                continue
        moves.append([cube, lo, hi])
    return [(cube, lo, hi) for cube, lo, hi in moves
            if np.linalg.norm(frames[hi + 1, cube] - frames[lo, cube]) >= min_travel]


SLIDE_HEIGHT = 0.3   # a move whose cube never rises this far above its start slides it (units)


def carried(points: np.ndarray, moves: list, lift: float, step: float):
    """(points, moves) with each sliding move's frames replaced by a carry of its cube: straight up
    `lift` units above the higher of its two ends, across, down onto its last planned position, one
    frame every `step` units; the other cubes stay where the move starts. points: (T, n, 3)."""
    out, new_moves, done, length = [], [], 0, 0   # length: frames in `out`
    for cube, lo, hi in moves:
        a, b = points[lo, cube], points[hi, cube]
        if points[lo:hi + 1, cube, 2].max() - a[2] >= SLIDE_HEIGHT:   # lifted: kept as planned
            segment, first = points[done:hi + 1], length + lo - done
        else:
            top = max(a[2], b[2]) + lift
            corners = [a, [a[0], a[1], top], [b[0], b[1], top], b]
            path = [a]
            for p, q in zip(corners[:-1], corners[1:]):
                p, q = np.asarray(p, float), np.asarray(q, float)
                k = max(1, int(np.ceil(np.linalg.norm(q - p) / step)))
                path.extend(p + (q - p) * (np.arange(1, k + 1) / k)[:, None])
            arc = np.repeat(points[lo][None], len(path), axis=0)
            arc[:, cube] = path
            segment, first = np.concatenate([points[done:lo], arc]), length + lo - done
        out.append(segment)
        length += len(segment)
        new_moves.append((cube, first, length - 1))
        done = hi + 1
    out.append(points[done:])
    return np.concatenate(out), new_moves


class CubePerformer:
    """The performer `Cubes.act` calls: scripted pre-positioning and drops around a learned policy.

    policy: a `DQLPolicy` (31 inputs: arm, one cube, its goal); n_cubes: cubes in the env.
    subgoal_ahead: plan frames between the cube and its goal (2 frames of 5 env steps = 10 steps).
    hover: height above the cube the gripper pre-positions at (units; 0.5 = 5 cm).
    moving_step, min_travel: `plan_moves`' thresholds (units per frame, units).
    subgoal_distance: the policy's goal is at least this far from the cube (units; the first plan
        point beyond `subgoal_ahead` frames that is; 0: exactly `subgoal_ahead` frames ahead).
    carry_slides: a planned move that slides its cube (never lifts it `SLIDE_HEIGHT` above where it
        starts) is followed as a carry instead (`carried`: up this many units, across, down); the
        play data's cubes are carried, not pushed (0: the plan as it is).
    """

    def __init__(self, policy, n_cubes: int, subgoal_ahead: int = 2,
                 done_radius: float = 0.2, preposition_steps: int = 25, drop_steps: int = 5, move_steps: int = 150,
                 hover: float = 0.5, moving_step: float = 0.1, min_travel: float = 0.3, subgoal_distance: float = 0.0,
                 carry_slides: float = 0.0, seed: int = 0):
        self.policy, self.n = policy, n_cubes
        self.subgoal_ahead, self.done_radius = subgoal_ahead, done_radius
        self.preposition_steps, self.drop_steps, self.move_steps = preposition_steps, drop_steps, move_steps
        self.hover, self.moving_step, self.min_travel = hover, moving_step, min_travel
        self.subgoal_distance, self.carry_slides = float(subgoal_distance), float(carry_slides)
        self.seed = seed
        self.reset()

    def reset(self):
        """Forget the current plan (a new episode)."""
        self._plan, self.generator = None, torch.Generator().manual_seed(self.seed)

    def cube(self, observation, i: int) -> np.ndarray:
        return np.asarray(observation[cube_slice(i)][:3], dtype=np.float64)

    def _holding(self, observation, i: int) -> bool:
        near = np.linalg.norm(self.cube(observation, i) - observation[EFFECTOR]) < 0.3
        return bool(near and observation[GRIPPER] > 0.6)

    def _begin(self, observation, plan):
        self._plan = plan
        self._points = np.asarray(plan).reshape(len(plan), self.n, 3)
        start = np.concatenate([self.cube(observation, i) for i in range(self.n)])
        self._moves = plan_moves(plan, start, self.n, self.moving_step, self.min_travel)
        if self._moves:   # the last move runs to the plan's end (the goal itself, `cut_at_goal`)
            cube, lo, _ = self._moves[-1]
            self._moves[-1] = (cube, lo, len(plan) - 1)
        if self.carry_slides > 0:
            self._points, self._moves = carried(self._points, self._moves, self.carry_slides, self.moving_step)
        self._move = -1
        self._next_move(observation, first=True)

    def _next_move(self, observation, first: bool = False):
        self._move += 1
        self._phase_steps = 0
        if self._move >= len(self._moves):
            self._phase = "finish"
            return
        cube, lo, _ = self._moves[self._move]
        self._point = lo
        holding = self._holding(observation, cube)
        self._phase = "follow" if holding else ("preposition" if first else "drop")

    def _scripted(self, observation, target: np.ndarray, grip: float) -> np.ndarray:
        action = np.zeros(5)
        action[:3] = np.clip((target - observation[EFFECTOR]) / POSITION_ACTION_SCALE, -1.0, 1.0)
        action[4] = grip
        return action

    def act(self, observation, plan, t: int) -> np.ndarray:
        if t == 0 or self._plan is not plan:
            self._begin(observation, plan)
        return self._step(np.asarray(observation, dtype=np.float64))

    def _step(self, observation) -> np.ndarray:
        """The current phase's action; a move found done hands the step on to the next phase."""
        self._phase_steps += 1
        if self._phase == "drop":          # lift and open, then pre-position for the next move
            if self._phase_steps > self.drop_steps:
                self._phase, self._phase_steps = "preposition", 1
            else:
                return np.array([0.0, 0.0, 1.0, 0.0, -1.0])
        if self._phase == "finish":
            return np.array([0.0, 0.0, 1.0, 0.0, -1.0])
        cube, lo, hi = self._moves[self._move]
        if self._phase == "preposition":
            above = self.cube(observation, cube) + [0.0, 0.0, self.hover]
            # done after preposition_steps, or once there (a replan mid-move does not start over)
            if self._phase_steps > self.preposition_steps or np.linalg.norm(above - observation[EFFECTOR]) < 0.1:
                self._phase, self._phase_steps = "follow", 1
            else:
                return self._scripted(observation, above, -1.0)
        here = self.cube(observation, cube)
        end = self._points[hi, cube]
        if np.linalg.norm(here - end) < self.done_radius or self._phase_steps > self.move_steps:
            self._next_move(observation)
            return self._step(observation) if self._phase != "follow" else self._follow(observation)
        return self._follow(observation)

    def _follow(self, observation) -> np.ndarray:
        cube, _, hi = self._moves[self._move]
        here = self.cube(observation, cube)
        # the plan point the cube has got to: the nearest within the next few subgoals (never back)
        window = self._points[self._point: min(self._point + 3 * self.subgoal_ahead, hi) + 1, cube]
        dist = np.linalg.norm(window - here, axis=-1)
        self._point += int(np.nonzero(dist <= dist.min() + 0.05)[0][-1])   # ties (a pause): the latest
        g = min(self._point + self.subgoal_ahead, hi)
        while g < hi and np.linalg.norm(self._points[g, cube] - here) < self.subgoal_distance:
            g += 1   # a plan pausing (or jittering) where the cube is: aim at where it goes next
        state = features(observation, cube, self._points[g, cube])
        return self.policy.act(torch.from_numpy(state), self.generator).numpy().astype(np.float64)


def performer_recipe(preset: str) -> str:
    """The performer recipe a planning preset names (its `performer.recipe`; default cpu)."""
    return load_preset(preset).performer.recipe


def performer_missing(task_name: str, preset: str, trained_on: str | None = None, root=None) -> str | None:
    """'performer_<recipe>/cube-<cubes>' when the performer a cube task would run with has no checkpoint."""
    cubes = trained_on or task_name.removeprefix("cube-")
    recipe = performer_recipe(preset)
    return None if has_performer(recipe, cubes, root) else f"performer_{recipe}/cube-{cubes}"


def attach_performer(task, preset: str, trained_on: str | None = None, root=None, train_if_missing: bool = False):
    """(task with its performer, the setting it adds to an episode's record).

    trained_on: the cube count whose play data the performer learnt from (None: the task's own;
    "single": Table 2's parenthetical column, one single-cube performer for every cube count).
    """
    trained_on = trained_on or task.cubes
    if trained_on not in CUBES:
        raise choice("performer trained_on cube count", trained_on, CUBES)
    recipe = performer_recipe(preset)
    policy, config = get_performer(recipe, trained_on, root, train_if_missing)
    task.performer = CubePerformer(policy, task.n, moving_step=task.moving_step)
    return task, dict(performer=f"{recipe}/cube-{trained_on}", performer_step=config["step"])
