"""Plans already made in this process, replayed instead of re-planned (the ant's performer trials).

The ant's three performer trials of one (task, seed) (paper Appendix; `mctd.eval.trials`) differ
only in the performer's noise: the env resets to the same state and the planner's generator is
seeded from (seed, task id) alone, so each trial's first plan is the same computation. `PlanMemo`
keys a plan by everything it is a function of: the column's planning identity (its episode setting
without the performer trial, `Cell.plan_identity`), the observation, the goal, the episode's elapsed
steps and the state of every
random generator planning may draw from (the episode's generator, torch's and numpy's global ones).
A hit hands back the stored result and leaves those generators as planning them left them, so an
episode plays exactly as without the memo (tests/test_plan_memo.py); its `planning_seconds` are the
plan's own cost as first measured. Held plans drop their search tree (kept only for figures, which
never use the memo).
"""
from __future__ import annotations

import dataclasses
import hashlib
from collections import OrderedDict

import numpy as np
import torch

from mctd.planners.base import Planner, PlanResult

MEMO_PLANS = 4096  # plans held (least recently used dropped): a column of 50 episodes x a few replans each, x trials


def _generator_states(generator: torch.Generator) -> tuple:
    return generator.get_state(), torch.get_rng_state(), np.random.get_state()


def _restore(generator: torch.Generator, states: tuple) -> None:
    generator.set_state(states[0])
    torch.set_rng_state(states[1])
    np.random.set_state(states[2])


def _digest(identity: str, observation, goal, elapsed: int, states: tuple) -> str:
    h = hashlib.sha256(f"{identity}|{elapsed}".encode())
    for array in (np.asarray(observation), np.asarray(goal), states[0].numpy(), states[1].numpy()):
        h.update(np.ascontiguousarray(array).tobytes())
    name, keys, pos, has_gauss, cached = states[2]
    h.update(f"{name}|{pos}|{has_gauss}|{cached!r}".encode() + keys.tobytes())
    return h.hexdigest()


class PlanMemo:
    """`bind(planner, identity)`: the planner, answering from this memo where it planned the same
    inputs before. `hits` / `misses` count the plans replayed / made."""

    def __init__(self, size: int = MEMO_PLANS):
        self.size, self.hits, self.misses = size, 0, 0
        self._plans: OrderedDict[str, tuple[PlanResult, tuple]] = OrderedDict()

    def bind(self, planner: Planner, identity: str) -> "MemoPlanner":
        return MemoPlanner(planner, identity, self)

    def for_cell(self, cell):
        """What a sweep plays `cell`'s episodes with: its planner through this memo where the cell has
        performer trials (`mctd.eval.cells.Cell`; only they repeat a plan), else the planner itself."""
        return self.bind(cell.planner, cell.plan_identity) if "performer_trial" in cell.setting else cell.planner

    def plan(self, planner: Planner, identity: str, task, observation, goal, generator, elapsed: int = 0) -> PlanResult:
        key = _digest(identity, observation, goal, elapsed, _generator_states(generator))
        if key in self._plans:
            self._plans.move_to_end(key)
            self.hits += 1
            result, after = self._plans[key]
            _restore(generator, after)
            return dataclasses.replace(result, info=dict(result.info))
        self.misses += 1
        result = planner.plan(task, observation, goal, generator, elapsed)
        self._plans[key] = dataclasses.replace(result, tree=None), _generator_states(generator)
        if len(self._plans) > self.size:
            self._plans.popitem(last=False)
        return result


@dataclasses.dataclass
class MemoPlanner:
    """A planner seen through a `PlanMemo` (what `run_episode` calls `plan` on)."""
    planner: Planner
    identity: str
    memo: PlanMemo

    def plan(self, task, observation, goal, generator, elapsed: int = 0) -> PlanResult:
        return self.memo.plan(self.planner, self.identity, task, observation, goal, generator, elapsed)
