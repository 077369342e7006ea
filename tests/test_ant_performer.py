"""The ant performer (issue 38): DQL on navigate data, goals relabelled from the ant's own later (x, y)."""
import numpy as np
import pytest
import torch

from mctd.__main__ import main
from mctd.errors import ConfigError
from mctd.performer.ant_goals import AntGoalTransitions
from mctd.performer.training import ANT_KIND, load_performer, train_ant_performer


def test_a_sample_is_a_step_its_action_and_a_later_position_of_its_own_episode():
    episodes, length = 3, 60
    obs = np.zeros((episodes, length, 29), dtype=np.float32)
    obs[..., 0] = 1000 * np.arange(episodes)[:, None] + np.arange(length)[None, :]  # x names (episode, step)
    obs[..., 1] = 0.5
    obs[..., 2:] = np.random.default_rng(0).normal(size=(episodes, length, 27))
    actions = np.random.default_rng(1).uniform(-1, 1, (episodes, length, 8)).astype(np.float32)
    b = AntGoalTransitions(obs, actions).sample(np.random.default_rng(2), 512)
    assert b["state"].shape == (512, 31) and b["next_state"].shape == (512, 31) and b["action"].shape == (512, 8)
    ep, t = np.divmod(b["state"][:, 0].astype(int), 1000)
    goal_ep, goal_t = np.divmod(b["state"][:, 29].astype(int), 1000)
    assert np.array_equal(goal_ep, ep) and (goal_t > t).all() and (goal_t < length).all()   # later, same episode
    assert (t < length - 11).all()                                                          # not near its end
    np.testing.assert_array_equal(b["state"][:, :29], obs[ep, t])
    np.testing.assert_array_equal(b["next_state"][:, :29], obs[ep, t + 1])
    np.testing.assert_array_equal(b["action"], actions[ep, t])
    np.testing.assert_array_equal(b["state"][:, 29:], b["next_state"][:, 29:])
    np.testing.assert_allclose(b["state"][:, 30], 0.5)
    np.testing.assert_allclose(b["reward"], np.exp(-(goal_t - t - 1)) - 1, rtol=1e-5, atol=1e-6)  # shaped, 0 on the goal
    assert not b["done"].any()                                                              # authors: never terminal


def test_ant_performer_training_resumes_exactly_and_its_checkpoint_is_checked(tmp_path, data_root):
    expert = (lambda x: np.zeros(8), "stub")  # a still ant: the data's actions are its noise
    kw = dict(episodes=2, episode_length=40, progress=False)
    train_ant_performer("small", "medium", expert, tmp_path / "straight", data_root, **kw)
    train_ant_performer("small", "medium", expert, tmp_path / "killed", data_root, max_steps=20, **kw)
    cfg = train_ant_performer("small", "medium", expert, tmp_path / "killed", data_root, **kw)
    assert cfg["step"] == 40 and cfg["kind"] == ANT_KIND and cfg["data"]["maze"] == "medium"
    a, _ = load_performer(tmp_path / "straight", ANT_KIND)
    b, config = load_performer(tmp_path / "killed", ANT_KIND)
    assert all(torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values()))
    assert (config["dql"]["state_dim"], config["dql"]["action_dim"]) == (31, 8)
    action = b.act(torch.zeros(31), torch.Generator().manual_seed(0))
    assert action.shape == (8,) and action.abs().max() <= 1
    with pytest.raises(ConfigError, match="is not a cube performer checkpoint"):
        load_performer(tmp_path / "killed")
    with pytest.raises(ConfigError, match="another performer or dataset"):
        train_ant_performer("small", "large", expert, tmp_path / "killed", data_root, **kw)


def test_the_performer_command_needs_one_kind_and_an_ant_its_expert(tmp_path, capsys):
    out = tmp_path / "p"
    assert main(["performer", "--out", str(out)]) == 2
    assert "give --cubes COUNT (the cube performer) or --ant MAZE" in capsys.readouterr().err
    assert main(["performer", "--ant", "tiny", "--expert", str(tmp_path), "--out", str(out)]) == 2
    assert "unknown ant maze 'tiny'; valid choices: medium, large, giant" in capsys.readouterr().err
    assert main(["performer", "--ant", "medium", "--out", str(out)]) == 2
    assert "--ant needs --expert DIR" in capsys.readouterr().err
    assert not out.exists()
