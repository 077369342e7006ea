"""The ant-maze navigate datasets: OGBench's loop with the expert handed in, seeded and resumable."""
import numpy as np
import pytest

from mctd.__main__ import main
from mctd.tasks import antmaze_data as ad


def test_the_expert_sees_the_state_without_xy_and_the_oracle_direction_and_gets_noise(tmp_path):
    seen = []

    def expert(x):
        seen.append(x)
        return np.full(8, 0.5)

    rec = ad.recipe("medium", "stub", episodes=2, episode_length=30)
    data = ad.load(ad.generate(rec, expert, tmp_path, chunk_episodes=1, progress=False), rec)
    assert data["observations"].shape == (2, 30, 29) and data["qpos"].shape == (2, 30, 15)
    x = np.array(seen)
    assert x.shape == (60, 29)
    np.testing.assert_allclose(np.linalg.norm(x[:, -2:], axis=-1), 1.0, atol=1e-5)  # a unit direction
    np.testing.assert_allclose(x[:30, :27], data["observations"][0, :, 2:], atol=1e-6)  # the state without x, y
    noise = data["actions"] - 0.5
    assert np.abs(data["actions"]).max() <= 1.0 and 0.15 < noise[data["actions"] < 1].std() < 0.25  # N(0, 0.2^2)


def test_generation_is_seeded_and_another_expert_is_another_dataset(tmp_path):
    rec = ad.recipe("medium", "stub", episodes=2, episode_length=20)
    a = ad.load(ad.generate(rec, lambda x: np.zeros(8), tmp_path / "a", chunk_episodes=1, progress=False), rec)
    b = ad.load(ad.generate(rec, lambda x: np.zeros(8), tmp_path / "b", chunk_episodes=1, progress=False), rec)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert ad.dataset_path(rec) != ad.dataset_path(ad.recipe("medium", "other", episodes=2, episode_length=20))
    assert ad.recipe("giant", "x")["episodes"] == 500 and ad.recipe("giant", "x", split="val")["episodes"] == 50


def test_ant_mazes_need_a_trained_expert_and_a_known_name(tmp_path, capsys):
    assert main(["generate", "antmaze-medium", "--root", str(tmp_path)]) == 2
    assert "ant mazes need --expert DIR" in capsys.readouterr().err
    assert main(["generate", "antmaze-tiny", "--expert", str(tmp_path), "--root", str(tmp_path)]) == 2
    assert "unknown ant maze 'antmaze-tiny'; valid choices: antmaze-medium, antmaze-large, antmaze-giant" in \
        capsys.readouterr().err
    assert not (tmp_path / "datasets").exists()
    with pytest.raises(Exception, match="unknown ant maze 'huge'"):
        ad.recipe("huge", "x")


def test_oracle_reach_runs_each_task_until_success_or_the_cap():
    still = ad.oracle_reach("medium", lambda x: np.zeros(8), task_ids=(1, 2), max_steps=15)
    assert [r["task_id"] for r in still] == [1, 2]
    assert all(not r["success"] and r["steps"] == 15 for r in still)  # an ant that does not move
