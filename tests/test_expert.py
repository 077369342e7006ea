import json

import numpy as np
import pytest
import torch

from mctd.errors import ConfigError
from mctd.expert.sac import SAC, SACConfig
from mctd.expert.training import train_expert

TINY = dict(hidden=(16, 16), batch_size=16, train_steps=300, seed_steps=60, replay_size=1000, episode_steps=50)


def test_squashed_gaussian_log_prob_matches_the_change_of_variables():
    torch.manual_seed(0)
    agent = SAC(5, 3, SACConfig(hidden=(8,)))
    obs = torch.randn(4000, 5)
    a, logp = agent.actor(obs, torch.Generator().manual_seed(1))
    assert a.abs().max() < 1 and logp.shape == (4000,)
    # same draw by hand: u ~ N(mean, std), log p(a) = log N(u) - sum log(1 - tanh(u)^2)
    h = agent.actor.body(obs)
    mean, std = agent.actor.mean(h), agent.actor.log_std(h).clamp(-5, 2).exp()
    u = mean + torch.randn(mean.shape, generator=torch.Generator().manual_seed(1)) * std
    ref = torch.distributions.Normal(mean, std).log_prob(u).sum(-1) - torch.log(1 - torch.tanh(u) ** 2).sum(-1)
    assert torch.allclose(logp, ref, atol=1e-3)
    assert agent.target_entropy == -1.5


def test_update_moves_each_loss_in_its_own_parameters():
    agent = SAC(4, 2, SACConfig(hidden=(8, 8)))
    g = torch.Generator().manual_seed(0)
    batch = dict(observations=torch.randn(32, 4), actions=torch.rand(32, 2) * 2 - 1, rewards=torch.randn(32),
                 masks=torch.ones(32), next_observations=torch.randn(32, 4))
    target0 = [p.clone() for p in agent.target.parameters()]
    critic0 = [p.clone() for p in agent.critics.parameters()]
    info = agent.update(batch, g)
    assert set(info) >= {"critic_loss", "actor_loss", "alpha", "entropy"}
    moved = [not torch.equal(a, b) for a, b in zip(critic0, agent.critics.parameters())]
    assert all(moved)
    # targets move by tau of the way toward the critics' new values
    for t0, t1, c1 in zip(target0, agent.target.parameters(), agent.critics.parameters()):
        assert torch.allclose(t1, t0 + 0.005 * (c1 - t0), atol=1e-7)
    assert float(agent.log_alpha) != 0.0


def test_a_stopped_run_resumes_to_the_same_expert_as_an_unbroken_one(tmp_path):
    cfg = SACConfig(**TINY)
    whole = train_expert(tmp_path / "whole", cfg, checkpoint_every=100, log_every=50, progress=False)
    part = train_expert(tmp_path / "split", cfg, stop_at=120, checkpoint_every=100, log_every=50, progress=False)
    assert part["step"] == 150 and whole["step"] == 300  # stopped at the episode end after step 120
    resumed = train_expert(tmp_path / "split", cfg, checkpoint_every=100, log_every=50, progress=False)
    assert resumed["step"] == 300
    a = torch.load(tmp_path / "whole" / "train_state.pt", weights_only=False)
    b = torch.load(tmp_path / "split" / "train_state.pt", weights_only=False)
    for k, v in a["model"].items():
        assert torch.equal(v, b["model"][k]), k
    steps = [json.loads(line)["step"] for line in (tmp_path / "split" / "train_log.jsonl").read_text().splitlines()]
    assert steps == [50, 100, 150, 200, 250, 300]
    with pytest.raises(ConfigError, match="another recipe"):
        train_expert(tmp_path / "split", SACConfig(**dict(TINY, lr=1e-3)), progress=False)


def test_direction_speed_of_a_saved_expert_is_measured_on_seeded_episodes(tmp_path):
    from mctd.expert.evaluation import direction_speed, load_actor

    train_expert(tmp_path / "e", SACConfig(**TINY), progress=False)
    agent = load_actor(tmp_path / "e")
    before = np.random.get_state()[1].copy()
    one, two = direction_speed(agent, episodes=2, steps=30), direction_speed(agent, episodes=2, steps=30)
    assert np.array_equal(np.random.get_state()[1], before)  # numpy's global generator is given back
    assert one == two and len(one["speed_per_episode"]) == 2 and 0.0 <= one["fell"] <= 1.0
    assert one["speed_per_step"] == pytest.approx(np.mean(one["speed_per_episode"]))
    other = direction_speed(agent, episodes=2, steps=30, seed=7)
    assert other["speed_per_episode"] != one["speed_per_episode"]  # other episodes, other directions
    assert 0 < abs(one["speed_per_step"]) < 1.0  # an ant moves, but well under 1 unit per step


def test_an_exported_expert_is_float16_and_acts_as_the_trained_one_to_half_precision(tmp_path, capsys):
    from safetensors.torch import load_file

    from mctd.__main__ import main
    from mctd.expert.evaluation import expert_policy

    train_expert(tmp_path / "e", SACConfig(**TINY), progress=False)
    assert main(["expert", "--out", str(tmp_path / "e"), "--export", str(tmp_path / "x")]) == 0
    assert sorted(p.name for p in (tmp_path / "x").iterdir()) == ["actor.safetensors", "config.json"]  # no log yet
    assert {v.dtype for v in load_file(str(tmp_path / "x" / "actor.safetensors")).values()} == {torch.float16}
    (full, a), (half, b) = expert_policy(tmp_path / "e"), expert_policy(tmp_path / "x")
    x = np.random.default_rng(0).normal(size=29)
    assert a != b and np.abs(full(x) - half(x)).max() < 1e-2
    assert main(["expert", "--out", str(tmp_path / "none"), "--export", str(tmp_path / "y")]) == 2
    assert "holds no trained expert" in capsys.readouterr().err and not (tmp_path / "y").exists()
