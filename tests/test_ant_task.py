"""The ant maze task (issue 38): the point maze's planning on the ant's (x, y), a learned performer acting."""
import numpy as np
import pytest
import torch

from mctd.errors import ConfigError
from mctd.performer.ant_task import AntPerformer
from mctd.tasks import ANT_TASKS, get_dataset, get_task


class Recorder:
    """A stand-in DQL policy: remembers each input and answers with a fixed action."""

    def __init__(self):
        self.inputs = []

    def act(self, state, generator=None):
        self.inputs.append(state.numpy().copy())
        return torch.full((8,), 0.25)


def test_the_ant_task_plans_positions_and_plays_ogbench_ant_episodes():
    task = get_task("antmaze-medium", frame_stride=5)
    assert task.name == "antmaze-medium" and task.state_dim == 2 and task.horizon == 500
    assert get_task("antmaze-giant").episode_steps == 1500 and task.episode_steps == 1000
    env = task.make_env()
    try:
        with pytest.raises(ConfigError, match="needs a performer"):
            task.act(np.zeros(29), np.zeros((3, 2)), 0)
        task.performer = AntPerformer(Recorder(), task.frame_stride)
        obs, goal = task.reset(env, 1, seed=0)
        start, task_goal = task.task_start_goal(1)
        assert obs.shape == (29,) and np.allclose(task.planned_state(obs), start, atol=0.2)  # noise removed
        np.testing.assert_allclose(goal, task_goal, atol=1e-6)
        action = task.act(obs, np.stack([start, task_goal]), 0)
        assert action.shape == (8,) and np.allclose(action, 0.25)
        obs, _, _, _, info = env.step(action)
        assert not info["success"]
    finally:
        env.close()


def test_the_performer_aims_ten_steps_ahead_and_advances_within_one_unit():
    policy = Recorder()
    performer = AntPerformer(policy, frame_stride=5)        # 10 env steps = 2 planned frames
    plan = np.stack([np.arange(1.0, 8.0), np.zeros(7)], axis=1)   # (1, 0) ... (7, 0)
    obs = np.zeros(29)
    performer.act(obs, plan, 0)
    np.testing.assert_allclose(policy.inputs[-1][29:], [3.0, 0.0])       # point 0: frame 2 ahead
    np.testing.assert_allclose(policy.inputs[-1][:29], obs)
    obs[:2] = [2.5, 0.0]                                                   # within 1 of it: advance by 2
    performer.act(obs, plan, 1)
    np.testing.assert_allclose(policy.inputs[-1][29:], [5.0, 0.0])
    obs[:2] = [3.0, 0.0]                                                   # 2 from it: it stays
    performer.act(obs, plan, 2)
    np.testing.assert_allclose(policy.inputs[-1][29:], [5.0, 0.0])
    obs[:2] = [4.5, 0.0]                                                   # point 4: 2 ahead is the last point
    performer.act(obs, plan, 3)
    np.testing.assert_allclose(policy.inputs[-1][29:], [7.0, 0.0])
    obs[:2] = [6.9, 0.0]                                                   # there: it holds the last point
    performer.act(obs, plan, 4)
    np.testing.assert_allclose(policy.inputs[-1][29:], [7.0, 0.0])
    performer.act(obs, plan[::-1].copy(), 5)                               # a new plan starts over
    np.testing.assert_allclose(policy.inputs[-1][29:], [5.0, 0.0])


def test_ant_datasets_are_their_experts_xy_windows(tmp_path):
    assert ANT_TASKS == ("antmaze-medium", "antmaze-large", "antmaze-giant")
    with pytest.raises(ConfigError, match="data is its expert's"):
        get_dataset("antmaze-medium", root=tmp_path)
    data = get_dataset("antmaze-medium", frame_stride=5, episodes=2, root=tmp_path, progress=False,
                       expert=(lambda x: np.zeros(8), "stub"))
    assert data.state_dim == 2 and data.recipe["expert"] == "stub" and data.task == "antmaze-medium"


def test_an_ant_column_without_its_performer_is_skipped_and_named(tmp_path, capsys):
    from mctd.eval.cells import prepare_cell
    from mctd.eval.sweep import missing_models
    from mctd.performer.ant_task import ant_performer_missing

    assert ant_performer_missing("antmaze-large", "cpu", tmp_path) == "performer_cpu/antmaze-large"
    (tmp_path / "cpu" / "antmaze-large").mkdir(parents=True)
    (tmp_path / "cpu" / "antmaze-large" / "config.json").write_text("{}")  # a planner, no performer
    assert prepare_cell("cpu", "antmaze-large", "MCTD", "mctd", {}, tmp_path) is None
    assert "no performer_cpu/antmaze-large checkpoint for antmaze-large: MCTD skipped" in capsys.readouterr().out
    assert "performer_cpu/antmaze-large" in missing_models("cpu", ["antmaze-large"], ["mctd"], tmp_path)


def test_js_start_span_on_both_mazes_is_the_releases_ten_env_steps_unless_set():
    from mctd.tasks.antmaze import AntMaze
    from mctd.tasks.pointmaze import PointMaze

    assert get_task("antmaze-medium", frame_stride=5).start_frames == 2     # 10 env steps on sparse plans
    assert AntMaze("large", frame_stride=1).start_frames == 10 and AntMaze("large", frame_stride=3).start_frames == 4
    assert AntMaze("giant", frame_stride=5, start_frames=10).start_frames == 10
    assert PointMaze("medium", frame_stride=5).start_frames == 2 and PointMaze("large").start_frames == 10
    for bad in (0, 2.5, True):
        with pytest.raises(ConfigError, match=f"start_frames must be an int >= 1, got {bad!r}"):
            AntMaze("medium", frame_stride=5, start_frames=bad)

