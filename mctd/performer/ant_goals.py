"""Goal-relabelled transitions from navigate data for the ant performer (paper Appendix
"Value-Learning Policy"; the authors' DQL on `antmaze-<maze>-navigate`).

The performer sees the ant's whole 29-D observation and a goal (x, y): the planned position 10
points ahead when it follows a plan. A sample is a step t of a navigate episode with, as goal, the
ant's own (x, y) at a later step of that episode (`goal_data.relabel`, the cube performer's
relabelling); reward exp(-d) - 1 with d the distance of the ant's next (x, y) to the goal (the
authors' shaped reward, shifted to end at 0). As in the authors' code no transition is terminal.
"""
from __future__ import annotations

import numpy as np

from mctd.performer.goal_data import relabel
from mctd.tasks.antmaze_data import ANT_DIMS

ANT_FEATURE_DIM = ANT_DIMS["observations"] + 2
ANT_ACTION_DIM = ANT_DIMS["actions"]


def ant_features(observation: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Performer input (..., 31): the observation (x, y first) and the goal (x, y)."""
    return np.concatenate([np.asarray(observation, dtype=np.float32), np.asarray(goal, dtype=np.float32)], axis=-1)


class AntGoalTransitions:
    """Relabelled (state, action, reward, next state, done) batches from observations (E, L, 29) and
    actions (E, L, 8); geometric_p: the goal offset's Geometric parameter (authors 0.2)."""

    state_dim, action_dim = ANT_FEATURE_DIM, ANT_ACTION_DIM

    def __init__(self, observations: np.ndarray, actions: np.ndarray, geometric_p: float = 0.2, edge_margin: int = 10):
        self.obs, self.actions = observations, actions
        self.episodes, self.length, _ = observations.shape
        self.geometric_p, self.edge_margin = geometric_p, edge_margin

    def sample(self, rng: np.random.Generator, batch: int) -> dict[str, np.ndarray]:
        ep, t, goal_t = relabel(rng, batch, self.episodes, self.length, self.geometric_p, self.edge_margin)
        goal = self.obs[ep, goal_t, :2]
        d = np.linalg.norm(self.obs[ep, t + 1, :2] - goal, axis=-1)
        return dict(state=ant_features(self.obs[ep, t], goal), action=self.actions[ep, t].astype(np.float32),
                    reward=(np.exp(-d) - 1.0).astype(np.float32), next_state=ant_features(self.obs[ep, t + 1], goal),
                    done=np.zeros(batch, dtype=np.float32))
