"""Notebook 01's ant data and performer measured alone (issue 38), as the `ant_alone` table."""
import numpy as np
import pytest
from safetensors.torch import load_file, save_file

from mctd.eval.tables import read_table
from mctd.sections.ant_alone import ALONE_FILES, ant_alone_section, data_rows, performer_rows


def test_data_rows_measure_the_ants_step_per_env_step_and_per_planned_frame():
    t = np.arange(21, dtype=float)
    xy = np.stack([0.1 * t, 0.0 * t], axis=-1)                          # 0.1 a step along x
    obs = np.concatenate([np.stack([xy, 2 * xy]), np.full((2, 21, 27), 0.6)], axis=-1)  # episode 2 twice as fast
    obs[1, 16:, 2] = 0.27                                                # and on its back for its last 5 steps
    rec = dict(split="train", expert="abc", action_noise=0.2)
    rows = {r["metric"]: r for r in data_rows("medium", dict(observations=obs), rec, frame_stride=5)}
    assert rows["episodes"]["mean"] == 2 and rows["transitions"]["mean"] == 40
    assert rows["median (x, y) step per env step"]["mean"] == pytest.approx(0.15)      # median of 0.1s and 0.2s
    assert rows["95th percentile (x, y) step per env step"]["mean"] == pytest.approx(0.2)
    assert rows["median (x, y) step per planned frame (5 env steps)"]["mean"] == pytest.approx(0.75)
    assert rows["share of steps fallen over"]["mean"] == pytest.approx(5 / 42)
    assert rows["share of episodes that fall over"]["mean"] == pytest.approx(0.5)
    assert {r["task"] for r in rows.values()} == {"antmaze-medium"}
    assert "expert abc" in rows["episodes"]["setting"]


def test_performer_rows_give_binomial_errors_for_subgoals_and_the_oracle_ceiling_per_episode():
    report = dict(maze="large", performer_step=400,
                  subgoals=[dict(ahead=10, trials=100, budget=3, radius=1.0, success=0.9, median_start_distance=1.4,
                                 median_closest=0.6),
                            dict(ahead=50, trials=100, budget=3, radius=1.0, success=0.5, median_start_distance=6.0,
                                 median_closest=1.0)],
                  oracle=dict(success=0.6, episodes=[dict(success=s, fallen=not s and k == 4)
                                                     for k, s in enumerate((True, True, True, False, False))]))
    rows = performer_rows(report, "cpu")
    success = [r for r in rows if r["metric"] == "success"]
    assert [r["method"] for r in success] == ["performer, subgoal 10 env steps ahead", "performer, subgoal 50 env steps ahead",
                                              "performer following the BFS oracle's corridor (its ceiling)"]
    assert success[0]["std"] == pytest.approx(0.03) and success[1]["std"] == pytest.approx(0.05)
    assert success[2]["mean"] == pytest.approx(0.6) and success[2]["n"] == 5
    assert success[2]["std"] == pytest.approx(0.4899, abs=1e-4)
    assert rows[-1]["metric"] == "episodes that end with the ant fallen over" and rows[-1]["mean"] == pytest.approx(0.2)
    far = {r["metric"]: r["mean"] for r in rows if r["method"] == "performer, subgoal 50 env steps ahead"}
    assert far == {"success": 0.5, "median distance to the subgoal at the start": 6.0, "median closest distance reached": 1.0}
    assert all(r["task"] == "antmaze-large" and "step 400" in r["setting"] for r in rows)


def test_the_section_measures_a_maze_copies_a_committed_table_and_re_measures_only_what_changed(tmp_path, data_root,
                                                                                                 monkeypatch):
    import mctd.sections.ant_alone as section

    calls = []

    def expert():
        calls.append(1)
        return (lambda x: np.zeros(8)), "still"

    out = tmp_path / "measured"
    rows = ant_alone_section("small", ["medium"], expert, out, checkpoints_root=tmp_path / "none", dataset_root=data_root)
    assert calls == [1]
    assert {r["method"] for r in rows} == {"navigate data"}             # no performer checkpoint: data rows only
    assert next(r for r in rows if r["metric"] == "episodes")["mean"] == 3   # the small recipe's 3 episodes
    assert next(r for r in rows if r["metric"] == "median (x, y) step per env step")["mean"] < 0.05  # noise alone moves a still ant
    trained = ant_alone_section("small", ["medium"], expert, out, checkpoints_root=tmp_path / "ckpts",
                                train_if_missing=True, dataset_root=data_root, trials=2, seeds=1)
    added = [r for r in trained[len(rows):] if r["metric"] == "success"]  # subgoals 10, 50 ahead, the oracle's plan
    assert trained[:len(rows)] == rows and len(trained) == len(rows) + 8
    assert (tmp_path / "ckpts" / "performer_small" / "antmaze-medium" / "config.json").exists()
    assert [r["n"] for r in added] == [2, 2, 5]                          # 2 trials each; 5 tasks x 1 seed
    copied = ant_alone_section("small", ["medium"], expert, tmp_path / "shown", measure=False, committed=out)
    assert calls == [1, 1]                                               # not measured: the expert is never built
    assert copied == read_table(out / "ant_alone.csv") and all((tmp_path / "shown" / f).exists() for f in ALONE_FILES)
    assert ant_alone_section("small", ["large"], expert, tmp_path / "shown", measure=False, committed=out) == []
    played, real = [], section.performer_report                          # measuring again re-uses what is unchanged
    monkeypatch.setattr(section, "performer_report", lambda *a, **k: played.append(1) or real(*a, **k))
    again = ant_alone_section("small", ["medium"], expert, tmp_path / "again", committed=out,
                              checkpoints_root=tmp_path / "ckpts", dataset_root=data_root, trials=2, seeds=1)
    assert played == [] and again == read_table(out / "ant_alone.csv")
    weights = tmp_path / "ckpts" / "performer_small" / "antmaze-medium" / "model.safetensors"
    save_file({k: v + 1e-3 for k, v in load_file(str(weights)).items()}, str(weights))   # another performer
    ant_alone_section("small", ["medium"], expert, tmp_path / "retrained", committed=out,
                      checkpoints_root=tmp_path / "ckpts", dataset_root=data_root, trials=2, seeds=1)
    assert played == [1]                                                 # is measured again
