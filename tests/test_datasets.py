import numpy as np
import pytest

from mctd.errors import ConfigError
from mctd.diffusion.windows import PlanWindows
from mctd.tasks import pointmaze_data as data


@pytest.fixture(scope="module")
def tiny(data_root):
    rec = data.recipe("medium", episodes=6, episode_length=301, seed=1)
    return rec, data.load(data.generate(rec, data_root, chunk_episodes=4, progress=False), rec)


def test_recipe_defaults_are_ogbench_sizes():
    assert data.recipe("medium")["episodes"] == 1000 and data.recipe("medium")["episode_length"] == 1001
    assert data.recipe("giant")["episodes"] == 500 and data.recipe("giant")["episode_length"] == 2001
    stitch = data.recipe("large", "stitch")
    assert (stitch["episodes"], stitch["episode_length"]) == (5000, 201)
    val = data.recipe("medium", split="val")
    assert val["episodes"] == 100 and val["seed"] != data.recipe("medium")["seed"]
    with pytest.raises(ConfigError, match="unknown dataset 'play'"):
        data.recipe("medium", "play")


def test_episodes_have_recipe_shapes_and_noise_statistics(tiny):
    rec, d = tiny
    assert d["observations"].shape == (6, 301, 2) and d["actions"].shape == (6, 301, 2)
    assert d["terminals"][:, -1].tolist() == [1.0] * 6 and d["terminals"][:, :-1].sum() == 0
    a = d["actions"]
    assert np.abs(a).max() <= 1.0
    # Unit oracle direction + N(0, 0.5^2) clipped: the per-step position change is 0.2 * action.
    # Away from walls the point moves by 0.2 * action (walls block the rest).
    steps = np.diff(d["observations"], axis=1)
    free = np.linalg.norm(steps - 0.2 * a[:, :-1], axis=-1) < 0.02
    assert free.mean() > 0.8
    # Noise: the action minus the clipped unit oracle direction has std ~0.5 before clipping.
    assert 0.3 < np.std(a - a.mean(axis=(0, 1))) < 0.8
    assert 0.15 < np.linalg.norm(steps, axis=-1).mean() < 0.25
    assert np.abs(d["qvel"]).std() < 0.1  # the point env zeroes qvel every step


def test_generation_is_deterministic_given_the_seed(tiny, tmp_path):
    rec, d = tiny
    same = data.load(data.generate(rec, tmp_path, chunk_episodes=4, progress=False))
    np.testing.assert_array_equal(same["observations"], d["observations"])
    other = data.load(data.generate(dict(rec, seed=rec["seed"] + 1), tmp_path, chunk_episodes=4, progress=False))
    assert not np.array_equal(other["observations"], d["observations"])


def test_generation_resumes_from_finished_chunks(tmp_path):
    rec = data.recipe("medium", episodes=4, episode_length=101, seed=2)
    full = data.load(data.generate(rec, tmp_path / "full", chunk_episodes=2, progress=False))
    # Simulate a kill after the first chunk: keep only chunk 0 in the parts directory.
    root = tmp_path / "killed"
    final = data.dataset_path(rec, root)
    data.generate(rec, root, chunk_episodes=2, progress=False)
    parts = final.with_suffix(".parts")
    parts.mkdir()
    with np.load(final) as f:  # a finished chunk, marked so we can tell it was reused
        np.savez(parts / "00000.npz", **{k: f[k][:2] + (1000 if k == "observations" else 0) for k in f.files})
    final.unlink()
    resumed = data.load(data.generate(rec, root, chunk_episodes=2, progress=False))
    np.testing.assert_array_equal(resumed["observations"][:2], full["observations"][:2] + 1000)
    np.testing.assert_array_equal(resumed["observations"][2:], full["observations"][2:])
    assert not parts.exists()


def test_two_generators_share_the_chunks_and_one_publishes_the_file(tmp_path):
    import fcntl
    import threading

    rec = data.recipe("medium", episodes=4, episode_length=101, seed=3)
    full = data.load(data.generate(rec, tmp_path / "full", chunk_episodes=2, progress=False))
    final = data.dataset_path(rec, tmp_path / "shared")
    parts = final.with_suffix(".parts")
    parts.mkdir(parents=True)
    done = []
    with open(parts / "00000.lock", "w") as held:  # another process is writing chunk 0
        fcntl.flock(held, fcntl.LOCK_EX)
        helper = threading.Thread(target=lambda: done.append(data.generate(rec, tmp_path / "shared", chunk_episodes=2,
                                                                         progress=False)))
        helper.start()
        helper.join(timeout=30.0)
        # it wrote the free chunk 1, left chunk 0 alone and waits for it
        assert helper.is_alive() and (parts / "00001.npz").exists() and not (parts / "00000.npz").exists()
        with np.load(data.generate(rec, tmp_path / "full", progress=False)) as f:  # "the other process" finishes
            np.savez(parts / "00000.npz", **{k: f[k][:2] + (1000 if k == "observations" else 0) for k in f.files})
        fcntl.flock(held, fcntl.LOCK_UN)
    helper.join(timeout=60)
    shared = data.load(final, rec)
    assert done == [final] and not parts.exists()
    np.testing.assert_array_equal(shared["observations"][:2], full["observations"][:2] + 1000)  # reused, not redone
    np.testing.assert_array_equal(shared["observations"][2:], full["observations"][2:])


def test_loader_errors_name_the_problem(tiny, tmp_path):
    rec, d = tiny
    with pytest.raises(ConfigError, match="does not exist"):
        data.load(tmp_path / "missing.npz")
    path = tmp_path / "trunc.npz"
    np.savez_compressed(path, **d)
    raw = path.read_bytes()
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ConfigError, match="truncated"):
        data.load(path)
    np.savez(path, observations=d["observations"])
    with pytest.raises(ConfigError, match=r"lacks keys \['actions'"):
        data.load(path)
    np.savez(path, **{**d, "actions": d["actions"].astype(np.float64)})
    with pytest.raises(ConfigError, match="actions has dtype float64"):
        data.load(path)
    np.savez(path, **d)
    with pytest.raises(ConfigError, match="does not match its recipe"):
        data.load(path, dict(rec, episodes=7))


def test_plan_windows_are_lazy_strided_and_normalised(tiny):
    _, d = tiny
    obs = d["observations"]
    w = PlanWindows(obs, horizon=100, frame_stride=5)
    assert len(w) == 6 * (301 - 100) and w.frames == 20
    b = w.batch(np.array([0, len(w) - 1]))
    assert b.shape == (2, 21, 2)
    np.testing.assert_allclose(b[0] * w.std + w.mean, obs[0, 0:101:5], atol=1e-5)
    np.testing.assert_allclose(b[1] * w.std + w.mean, obs[5, 200:301:5], atol=1e-5)
    assert not np.shares_memory(b, obs) and w.obs is obs  # no window tensor is materialised
    with pytest.raises(ConfigError, match="not a multiple of frame_stride"):
        PlanWindows(obs, horizon=101, frame_stride=5)
