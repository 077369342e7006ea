"""Goal-relabelled transitions from play data for the cube performer (paper: DQL on the play data).

The performer sees the arm (19 dims), the one cube it moves (9 dims) and that cube's goal position
(3): 31 inputs whatever the cube count, so a performer trained on single-cube data runs on every
cube count (Table 2's parenthetical column). A sample is a step t of a play episode, the cube that
moves most over the next k steps (a random cube when none moves more than `still`), and as goal
that cube's position k steps later, with k uniform in [0, 10 G) for one G ~ Geometric(0.2) per batch
(the authors' relabelling; clamped at the episode's end).
"""
from __future__ import annotations

import numpy as np

from mctd.tasks.cube_data import CUBE_DIMS, PROPRIO_DIMS

FEATURE_DIM = PROPRIO_DIMS + CUBE_DIMS + 3
ACTION_DIM = 5


def cube_slice(i: int) -> slice:
    """Observation dims of cube i (position 3, quaternion 4, yaw cos/sin 2)."""
    return slice(PROPRIO_DIMS + CUBE_DIMS * i, PROPRIO_DIMS + CUBE_DIMS * (i + 1))


def features(observation: np.ndarray, cube, goal: np.ndarray) -> np.ndarray:
    """Performer input (..., 31): arm dims, cube `cube`'s dims (int or (...,) int array), its goal (..., 3)."""
    obs = np.asarray(observation, dtype=np.float32)
    cube = np.asarray(cube)
    idx = PROPRIO_DIMS + CUBE_DIMS * cube[..., None] + np.arange(CUBE_DIMS)
    own = np.take_along_axis(obs, idx, axis=-1) if cube.ndim else obs[..., idx]
    return np.concatenate([obs[..., :PROPRIO_DIMS], own, np.asarray(goal, dtype=np.float32)], axis=-1)


def relabel(rng: np.random.Generator, batch: int, episodes: int, length: int, geometric_p: float = 0.2,
            edge_margin: int = 10) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(episode, step t, goal step) of a batch (the authors' relabelling): t uniform in the episode but
    its last `edge_margin` + 1 steps, goal step t + k with k uniform in [0, 10 G) for one
    G ~ Geometric(`geometric_p`) per batch, clamped into (t, the episode's end]."""
    ep = rng.integers(0, episodes, batch)
    t = rng.integers(0, length - edge_margin - 1, batch)
    scale = 10 * rng.geometric(geometric_p)
    goal_t = np.maximum(np.minimum(t + rng.integers(0, scale, batch), length - 1), t + 1)
    return ep, t, goal_t


class GoalTransitions:
    """Relabelled (state, action, reward, next state, done) batches from episode arrays.

    observations (E, L, D), actions (E, L, 5); reward = exp(-d) - 1 with d the moved cube's distance
    to the goal after the step (units), done when d < reach_radius (the authors' shaped reward,
    shifted to end at 0). geometric_p: the offset scale's Geometric parameter; still: displacement
    (units) below which no cube counts as moved.
    """

    def __init__(self, observations: np.ndarray, actions: np.ndarray, geometric_p: float = 0.2,
                 reach_radius: float = 0.1, still: float = 0.2, edge_margin: int = 10):
        self.obs, self.actions = observations, actions
        self.episodes, self.length, dim = observations.shape
        self.n_cubes = (dim - PROPRIO_DIMS) // CUBE_DIMS
        self.geometric_p, self.reach_radius, self.still = geometric_p, reach_radius, still
        self.edge_margin = edge_margin
        self.positions = np.stack([observations[..., cube_slice(i)][..., :3] for i in range(self.n_cubes)], axis=2)

    state_dim, action_dim = FEATURE_DIM, ACTION_DIM

    def sample(self, rng: np.random.Generator, batch: int) -> dict[str, np.ndarray]:
        ep, t, goal_t = relabel(rng, batch, self.episodes, self.length, self.geometric_p, self.edge_margin)
        moved = np.linalg.norm(self.positions[ep, goal_t] - self.positions[ep, t], axis=-1)      # (B, n)
        cube = np.where(moved.max(axis=1) > self.still, moved.argmax(axis=1), rng.integers(0, self.n_cubes, batch))
        goal = self.positions[ep, goal_t, cube]
        now, nxt = self.obs[ep, t], self.obs[ep, t + 1]
        d = np.linalg.norm(self.positions[ep, t + 1, cube] - goal, axis=-1)
        return dict(state=features(now, cube, goal), action=self.actions[ep, t].astype(np.float32),
                    reward=(np.exp(-d) - 1.0).astype(np.float32), next_state=features(nxt, cube, goal),
                    done=(d < self.reach_radius).astype(np.float32))
