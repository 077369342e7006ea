"""Performer trials (ant maze, paper Appendix): one column per trial, merged back into the mean and the best."""
import json

import pytest

from mctd.errors import ConfigError
from mctd.eval.failures import FAILURE_CLASSES
from mctd.eval.trials import best_label, column_label, failure_split, merge_trials, trial_columns


def record(label, task_id, seed, success):
    return dict(task="antmaze-medium", label=label, task_id=task_id, seed=seed, success=success)


def test_a_column_becomes_one_per_trial_and_merges_back_into_its_mean_and_best():
    columns = trial_columns([("MCTD", "mctd", {"max_search": 5})], 3)
    assert columns == [(f"MCTD [performer trial {k + 1}]", "mctd", {"max_search": 5, "performer_trial": k})
                       for k in range(3)]
    assert column_label(columns[2][0]) == "MCTD" and column_label("MCTD") == "MCTD"
    records = [record(columns[k][0], 1, 0, s) for k, s in enumerate((0.0, 1.0, 0.0))]
    records += [record(columns[k][0], 2, 0, 0.0) for k in range(3)]
    records += [record(columns[k][0], 1, 1, 1.0) for k in range(2)]     # seed 1 lacks its third trial
    merged = {(r["label"], r["task_id"], r["seed"]): r["success"] for r in merge_trials(records, 3)}
    assert merged == {("MCTD", 1, 0): pytest.approx(1 / 3), (best_label("MCTD", 3), 1, 0): 1.0,
                      ("MCTD", 2, 0): 0.0, (best_label("MCTD", 3), 2, 0): 0.0}
    assert best_label("MCTD", 3) == "MCTD (best of 3 performer trials)"
    failed = [dict(r, last_plan_value=v) for r, v in zip(records[:4], (0.6, 0.0, 0.0, 0.3)) if not r["success"]]
    split = {r["metric"]: (r["mean"], r["n"]) for r in failure_split(failed + [records[5]], {"MCTD": "s"})}
    # the 3 failures with a plan value: trial 1 of tasks 1 and 2 planned the goal, trial 3 of task 1 did not
    assert split == {"plan reached the goal, performer did not": (pytest.approx(2 / 3), 3),
                     "plan did not reach the goal": (pytest.approx(1 / 3), 3)}
    noted = [dict(r, fallen=f) for r, f in zip(failed, (True, False, False))]
    split = {r["metric"]: (r["mean"], r["n"]) for r in failure_split(noted, {"MCTD": "s"})}
    assert split["the ant ended fallen over"] == (pytest.approx(1 / 3), 3)
    assert split["plan did not reach the goal"] == (pytest.approx(1 / 3), 3)
    with pytest.raises(ValueError, match="trials must be >= 1"):
        trial_columns(columns, 0)


def test_an_ant_table_plays_each_trial_as_its_own_episode_and_reports_mean_and_best(tmp_path, data_root, monkeypatch):
    """The real path with tiny numbers: the small preset's denoiser and performer trained on the spot
    from the committed expert's data, one task, one seed, three performer trials."""
    import mctd.sections.maze as maze
    from mctd.eval.cells import prepare_cell
    from mctd.sections.paper_table import run_table

    calls = []
    monkeypatch.setattr(maze, "run_table", lambda *a, **k: calls.append((a, k)) or [])
    maze.maze_table("table1_antmaze", "small", ["medium", "giant"], [1], [0], tmp_path, methods=["mctd"])
    (table, columns, _, tasks, *_), kwargs = calls[0]
    assert tasks == ["antmaze-medium", "antmaze-giant"] and kwargs["trials"] == 3 and [c[0] for c in columns] == [
        "MCTD", "MCTD (tuned)"]                                      # Table 1's columns, on the ant mazes
    maze.maze_table("table1_pointmaze", "small", ["medium"], [1], [0], tmp_path, methods=["mctd"])
    assert calls[1][0][3] == ["pointmaze-medium"] and calls[1][1]["trials"] == 1
    monkeypatch.setenv("MCTD_CACHE", str(data_root))
    rows = run_table("table1_antmaze", [("Diffusion Forcing", "diffusion_forcing", {})], "small", ["antmaze-medium"],
                     [1], [0], tmp_path, tmp_path / "ckpt", train_if_missing=True, progress=False, trials=3)
    store = [json.loads(line) for line in (tmp_path / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["params"]["performer_trial"] for r in store) == [0, 1, 2]
    assert len({r["key"] for r in store}) == 3                      # each trial its own episode
    ours = {r["method"]: r for r in rows if r["source"] == "ours"}
    assert set(ours) == {"Diffusion Forcing", "Diffusion Forcing (best of 3 performer trials)"}
    successes = [r["success"] for r in store]
    assert ours["Diffusion Forcing"]["mean"] == pytest.approx(sum(successes) / 3)
    assert ours["Diffusion Forcing (best of 3 performer trials)"]["mean"] == max(successes)
    assert ours["Diffusion Forcing"]["setting"].endswith("mean of 3 performer trials")
    paper = {r["method"]: r["mean"] for r in rows if r["source"] == "paper"}
    assert paper == {"Diffusion Forcing": 0.90}                       # the paper's best-of-3, beside our mean
    assert all("last_plan_value" in r and isinstance(r["fallen"], bool) for r in store)
    failures = (tmp_path / "table1_antmaze_failures.csv").read_text()
    assert failures.count("Diffusion Forcing,") == (3 if sum(successes) < 3 else 0)   # the three shares, if any failed
    provenance = json.loads((tmp_path / "table1_antmaze.provenance.json").read_text())
    assert provenance["parameters"]["performer_trials"] == 3
    from mctd.sections.maze_failures import failure_section          # failure classes, the trials pooled
    classes = failure_section("small", ["medium"], [1], [0], tmp_path, None, tmp_path / "ckpt",
                              trial_columns([("Diffusion Forcing", "diffusion_forcing", {})], 3), table="ant_failures",
                              task_prefix="antmaze-")
    assert {r["method"] for r in classes} == ({"Diffusion Forcing"} if sum(successes) < 3 else set())
    classes = [r for r in classes if r["metric"] in FAILURE_CLASSES]   # (then the no_goal_plan split's shares)
    assert all(r["n"] == 3 - sum(successes) and "performer_trial" not in r["setting"] for r in classes)
    assert sum(r["mean"] for r in classes) == pytest.approx(1.0 if classes else 0.0)
    from mctd.__main__ import main                                    # the CLI's trials are the notebook's episodes
    cli = ["sweep", "--preset", "small", "--tasks", "antmaze-medium", "--methods", "diffusion_forcing", "--task-ids",
           "1", "--seeds", "0", "--store", str(tmp_path / "episodes.jsonl"), "--checkpoints", str(tmp_path / "ckpt")]
    assert main([*cli, "--performer-trials", "3"]) == 0
    assert len((tmp_path / "episodes.jsonl").read_text().splitlines()) == 3      # nothing new ran
    assert main([*cli, "--performer-trials", "0"]) == 2
    with pytest.raises(ConfigError, match="a performer_trial setting is for ant tasks, not pointmaze-medium"):
        prepare_cell("small", "pointmaze-medium", "X", "mctd", {"performer_trial": 1}, tmp_path / "ckpt", True)
