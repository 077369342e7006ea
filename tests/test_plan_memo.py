"""The plan memo (mctd.eval.plan_memo): an ant's performer trials replay their common first plan, and an
episode played through the memo is the episode played without it."""
from types import SimpleNamespace

import numpy as np
import torch

from mctd.eval.episodes import run_episode
from mctd.eval.plan_memo import PlanMemo
from mctd.performer.ant_task import AntPerformer
from mctd.planners.base import Planner
from mctd.tasks import get_task


class NoisyLine(Planner):
    """A stand-in planner that draws from every generator planning may use: a noisy line to the goal."""

    name = "noisy_line"

    def __init__(self):
        super().__init__(SimpleNamespace(nfe=0))
        self.calls, self.elapsed = 0, []

    def _plan(self, task, start, goal, generator, elapsed):
        self.calls += 1
        self.elapsed.append(elapsed)
        line = torch.linspace(0, 1, 12)[:, None] * (goal - start) + start
        noise = torch.randn(line.shape, generator=generator) * 0.1 + torch.rand(1).item() * 0.01 + np.random.rand() * 0.01
        return dict(plan=(line + noise).numpy())


class NoisyPolicy:
    """A stand-in DQL policy: actions that follow the plan's goal point, with noise from the performer
    trial's own stream."""

    def act(self, state, generator=None):
        toward = torch.tanh(state[29:31] - state[:2]).float().repeat(4)
        return 0.5 * toward + (torch.rand(8, generator=generator) - 0.5) * 0.2


def play(task, planner, trial, env):
    task.performer = AntPerformer(NoisyPolicy(), task.frame_stride, trial=trial)
    record = run_episode(task, planner, task_id=2, seed=3, open_loop_horizon=15, env=env, keep_trajectory=True)
    for timing in ("episode_seconds", "planning_seconds", "plans", "goal"):
        record.pop(timing)
    rollout = record.pop("rollout").tobytes()
    return record, rollout, torch.rand(1).item(), np.random.rand()   # the global generators as the episode left them


def test_performer_trials_replay_their_first_plan_and_play_as_without_the_memo():
    task = get_task("antmaze-medium", frame_stride=5)
    task.episode_steps = 30                      # two plans of 15 steps each
    env = task.make_env()
    try:
        memo, planner = PlanMemo(), NoisyLine()
        memo_played = [play(task, memo.bind(planner, "column"), trial, env) for trial in (0, 1)]
        assert (memo.misses, memo.hits) == (3, 1)    # trial 1's start is trial 0's; its second plan is its own
        assert planner.calls == 3 and memo_played[0][0]["replans"] == memo_played[1][0]["replans"] == 2
        assert planner.elapsed == [0, 15, 15]         # each plan is handed the steps its episode has run
        assert memo_played[0] != memo_played[1]       # the trials' performers differ
        plain_planner = NoisyLine()
        assert play(task, plain_planner, 1, env) == memo_played[1] and plain_planner.calls == 2
        other = memo.bind(NoisyLine(), "another column")
        play(task, other, 0, env)                     # another setting never answers from this one's plans
        assert memo.hits == 1 and other.planner.calls == 2
    finally:
        env.close()


def test_the_memo_holds_at_most_its_size_and_forgets_the_oldest():
    memo, planner = PlanMemo(size=2), NoisyLine()
    task = get_task("pointmaze-medium", frame_stride=5)
    bound = memo.bind(planner, "column")
    starts = [np.array([1.0, 1.0, 0.0, 0.0]), np.array([2.0, 1.0, 0.0, 0.0]), np.array([3.0, 1.0, 0.0, 0.0])]
    goal = np.array([5.0, 5.0])

    def plan(start):
        torch.manual_seed(0)
        np.random.seed(0)
        bound.plan(task, start, goal, torch.Generator().manual_seed(0))

    for start in starts + starts[2:]:            # the third start twice: held
        plan(start)
    assert (memo.misses, memo.hits) == (3, 1)
    plan(starts[0])                              # the first: dropped
    assert (memo.misses, memo.hits) == (4, 1)
    plan(starts[0])
    assert (memo.misses, memo.hits) == (4, 2)
    torch.manual_seed(0)
    np.random.seed(0)
    bound.plan(task, starts[0], goal, torch.Generator().manual_seed(0), elapsed=50)  # the same inputs later on
    assert (memo.misses, memo.hits) == (5, 2) and planner.elapsed[-1] == 50
