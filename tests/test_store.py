import json

import pytest

from mctd.eval.keys import record_key
from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import run_sweep, success_rows


def test_store_ignores_a_torn_line_and_never_duplicates(tmp_path):
    path = tmp_path / "episodes.jsonl"
    s = EpisodeStore(path)
    s.append(dict(key="a", success=1.0))
    s.append(dict(key="a", success=0.0))  # same key again: ignored
    with open(path, "a") as f:
        f.write('{"key": "b", "succ')      # a kill mid-write
    s2 = EpisodeStore(path)
    assert len(s2) == 1 and "a" in s2 and "b" not in s2
    s2.append(dict(key="b", success=0.0))
    assert [json.loads(x)["key"] for x in path.read_text().splitlines()] == ["a", "b"]


def test_a_superseding_record_replaces_its_key_now_and_when_read_again(tmp_path):
    path = tmp_path / "failures.jsonl"
    s = EpisodeStore(path)
    s.append(dict(key="a", failure="no_goal_plan"))
    s.append(dict(key="a", failure="wall_crossing"))                  # ignored
    s.append(dict(key="a", failure="no_goal_plan", goal_past_warp=True), supersede=True)
    assert s.get("a")["goal_past_warp"] and len(s) == 1
    again = EpisodeStore(path)
    assert len(path.read_text().splitlines()) == 2 and again.get("a") == s.get("a") and len(again) == 1


def test_a_store_reads_through_another_without_copying(tmp_path):
    base = EpisodeStore(tmp_path / "01" / "episodes.jsonl")
    base.append(dict(key="t|mctd|h|1|0", success=1.0))
    s = EpisodeStore(tmp_path / "05" / "episodes.jsonl", [base.path, tmp_path / "absent.jsonl"])
    assert "t|mctd|h|1|0" in s and s.get("t|mctd|h|1|0")["success"] == 1.0 and len(s) == 0
    s.append(dict(key="t|mctd|h|1|0", success=0.0))  # held by the base store: not written again
    s.append(dict(key="t|mctd|h|2|0", success=0.0))
    assert [json.loads(x)["key"] for x in s.path.read_text().splitlines()] == ["t|mctd|h|2|0"]
    assert s.get("t|mctd|h|3|0") is None and "t|mctd|h|2|0" not in base


@pytest.fixture(scope="module")
def sweep_args(small_ckpt):
    return dict(preset="small", tasks=["pointmaze-medium"], methods=["mctd"], task_ids=[1, 2], seeds=[0],
                overrides={"mctd": {"max_search": 3}}, checkpoints_root=small_ckpt.parent.parent, progress=False)


def test_sweep_resumes_after_interruption_without_duplicates(tmp_path, sweep_args):
    path = tmp_path / "episodes.jsonl"
    full = run_sweep(EpisodeStore(path), **sweep_args)
    assert len(full) == 2
    lines = path.read_text().splitlines()
    path.write_text(lines[0] + "\n" + lines[1][: len(lines[1]) // 2])  # killed while writing episode 2
    store = EpisodeStore(path)
    assert len(store) == 1
    resumed = run_sweep(store, **sweep_args)
    assert len(path.read_text().splitlines()) == 2
    # The rerun episode is identical (seeded), apart from wall-clock fields.
    clock = ("planning_seconds", "episode_seconds", "label")
    strip = lambda r: {k: v for k, v in r.items() if k not in clock}  # noqa: E731
    assert [strip(r) for r in resumed] == [strip(r) for r in full]
    again = run_sweep(store, **sweep_args)  # nothing left to run
    assert len(path.read_text().splitlines()) == 2 and len(again) == 2
    # another section's store reading this one through runs nothing and returns these episodes
    other = EpisodeStore(tmp_path / "05" / "episodes.jsonl", [path])
    shared = run_sweep(other, **sweep_args)
    assert not other.path.exists() or other.path.read_text() == ""
    assert [r["key"] for r in shared] == [r["key"] for r in full]


def test_success_rows_use_population_std_over_seeds():
    recs = [dict(task="t", label="MCTD", seed=s, task_id=i + 1, success=v) for s in range(10)
            for i, v in enumerate([1.0] * 5 if s else [1.0] * 4 + [0.0])]
    (r,) = success_rows(recs, "x")
    assert r["mean"] == pytest.approx(0.98) and r["std"] == pytest.approx(0.06) and r["n"] == 10
    assert record_key("t", "m", "h", 1, 2) == "t|m|h|1|2"


def test_success_rows_leave_out_a_seed_cut_short():
    recs = [dict(task="t", label="MCTD", seed=s, task_id=i, success=1.0) for s in range(3) for i in range(1, 6)]
    recs += [dict(task="t", label="MCTD", seed=3, task_id=i, success=0.0) for i in (1, 2)]  # stopped mid-seed
    (r,) = success_rows(recs, "x")
    assert r["n"] == 3 and r["mean"] == 1.0


def test_sweep_skips_a_method_without_a_checkpoint_and_names_it(tmp_path, sweep_args, capsys):
    from mctd.eval.sweep import missing_models

    args = dict(sweep_args, methods=["diffuser", "mctd"])  # no diffuser_small checkpoint under this root
    records = run_sweep(EpisodeStore(tmp_path / "episodes.jsonl"), **args)
    assert {r["method"] for r in records} == {"mctd"} and len(records) == 2
    assert "'diffuser_small' checkpoint for pointmaze-medium: Diffuser skipped" in capsys.readouterr().out
    assert missing_models("small", ["pointmaze-medium"], ["diffuser", "mctd"], sweep_args["checkpoints_root"]) == [
        "diffuser_small/pointmaze-medium"]


def test_checkpoint_steps_name_the_checkpoint_each_model_planned_with(tmp_path, sweep_args, small_ckpt):
    from mctd.diffusion.checkpoint import read_config
    from mctd.eval.sweep import checkpoint_steps

    records = run_sweep(EpisodeStore(tmp_path / "episodes.jsonl"), **sweep_args)
    step = read_config(small_ckpt)["step"]
    assert checkpoint_steps(records) == {"small/pointmaze-medium": [step]}
    older = [dict(r, params=dict(r["params"], checkpoint_step=1)) for r in records[:1]]
    assert checkpoint_steps(records + older) == {"small/pointmaze-medium": [1, step]}  # a mixed table lists both
