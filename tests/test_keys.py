import json
from pathlib import Path

import pytest

import mctd.eval.keys as keys
import mctd.planners.registry as registry
from mctd.eval.keys import SCHEMA, live_key, record_setting_hash, setting_hash
from mctd.errors import ConfigError
from mctd.eval.cells import guidance_setting, prepare_cell, with_start_frames
from mctd.eval.store import EpisodeStore
from mctd.tasks import get_task

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_STORES = sorted(ROOT.glob("figures/*/episodes.jsonl"))


def committed_records():
    for path in NOTEBOOK_STORES:
        for line in path.read_text().splitlines():
            rec = json.loads(line)
            if rec.get("schema") == SCHEMA:
                yield rec


def test_the_hash_changes_with_any_parameter_the_model_weights_or_the_task():
    base = dict(eta=0.0, max_search=500, preset="cpu", checkpoint_step=15000, weights="abc")
    h = setting_hash("pointmaze-medium", "mctd", base)
    assert h == setting_hash("pointmaze-medium", "mctd", dict(reversed(list(base.items()))))  # order-free
    for change in (dict(eta=1.0), dict(max_search=499), dict(weights="abd"), dict(checkpoint_step=15001)):
        assert setting_hash("pointmaze-medium", "mctd", dict(base, **change)) != h, change
    assert setting_hash("pointmaze-large", "mctd", base) != h and setting_hash("pointmaze-medium", "greedy", base) != h


def test_every_committed_episode_answers_to_the_key_its_own_record_gives():
    records = list(committed_records())
    assert len(records) > 4000  # the notebooks' episodes were migrated (scripts/migrate_stores.py)
    for rec in records:
        assert setting_hash(rec["task"], rec["method"], rec["params"]) == rec["param_hash"], rec["key"]
        if set(keys.introduced(rec["task"], rec["method"])) <= set(rec["params"]):  # nothing added since it ran
            assert record_setting_hash(rec) == rec["param_hash"] and live_key(rec) == rec["key"], rec["key"]


def test_every_parameter_a_planner_resolves_is_in_every_committed_record_or_introduced():
    names = {}
    for rec in committed_records():
        key = (rec["method"], rec["task"])
        if key not in names:
            names[key] = set(registry.default_params(rec["method"], get_task(rec["task"])))
        lacking = names[key] - set(rec["params"]) - set(keys.introduced(rec["task"], rec["method"]))
        assert not lacking, (f"{rec['key']} lacks {sorted(lacking)}: a parameter added since must be "
                             f"listed in mctd.eval.keys.INTRODUCED with the value earlier episodes ran with")


def test_a_new_planner_parameter_keeps_the_committed_episodes_found(monkeypatch, tmp_path):
    store_path = next(p for p in NOTEBOOK_STORES if p.parent.name == "05_ablations")
    before = EpisodeStore(store_path)
    mctd_keys = [k for k, r in before.records.items() if r.get("schema") == SCHEMA and r["method"] == "mctd"]
    assert mctd_keys
    # a new parameter's default joins every new sweep's setting (build_planner resolves all): unlisted,
    # the old records, which lack it, would answer to other keys than those sweeps look up
    rec = before.records[mctd_keys[0]]
    assert setting_hash(rec["task"], "mctd", dict(rec["params"], new_knob=7)) != rec["param_hash"]
    # listed in INTRODUCED with the value they ran with, every one answers to the new sweeps' key
    monkeypatch.setattr(keys, "INTRODUCED", {"mctd": {"new_knob": 7}})
    after = EpisodeStore(store_path)
    assert len(after) == len(before)
    for k in mctd_keys:
        r = before.records[k]
        now = dict(r["params"], **keys.TASK_INTRODUCED["pointmaze-"], new_knob=7) if "guidance" not in r["params"] \
            else dict(r["params"], new_knob=7)
        new_key = keys.record_key(r["task"], "mctd", setting_hash(r["task"], "mctd", now), r["task_id"], r["seed"])
        assert new_key in after and new_key not in before


def test_a_point_maze_cell_keys_its_guidance_and_finds_the_episodes_stored_before_it_did():
    """J's constants joined the position tasks' keys after Table 1 ran: a cell hashes them, and the
    records stored without them answer to the key of a cell at the values they ran with (10, 20, 2);
    the default cell, at the release's span (2 sparse frames), finds the episodes run at that span."""
    old = prepare_cell("cpu", "pointmaze-medium", "Diffusion Forcing", "diffusion_forcing", {"start_frames": 10})
    assert old.setting["guidance"] == dict(start_frames=10, guidance_start_weight=20.0, guidance_tanh_scale=2.0)
    store = EpisodeStore(ROOT / "figures/01_maze/episodes.jsonl")

    def stored(cell):
        return [r for k, r in store.records.items()
                if k.startswith(f"pointmaze-medium|diffusion_forcing|{cell.param_hash}|")]
    before = stored(old)
    assert len(before) >= 50 and all("guidance" not in r["params"] for r in before)
    default = prepare_cell("cpu", "pointmaze-medium", "Diffusion Forcing", "diffusion_forcing", {})
    assert guidance_setting(default.task)["guidance"]["start_frames"] == 2 and default.param_hash != old.param_hash
    found = stored(default)
    assert len(found) >= 50 and all(r["params"]["guidance"]["start_frames"] == 2 for r in found)


def test_a_columns_start_span_sets_up_a_copy_of_the_task_and_keys_its_episodes_apart():
    loaded = {}
    default = prepare_cell("cpu", "pointmaze-medium", "DF", "diffusion_forcing", {}, loaded=loaded)
    longer = prepare_cell("cpu", "pointmaze-medium", "DF, 10-frame span", "diffusion_forcing", {"start_frames": 10},
                          loaded=loaded)
    assert longer.task.start_frames == 10 and default.task.start_frames == 2  # the shared task is untouched
    assert longer.setting["guidance"]["start_frames"] == 10 and longer.param_hash != default.param_hash
    assert "start_frames" not in {k for k in longer.setting if k != "guidance"}  # not a planner parameter
    for bad in (0, "2", True):
        with pytest.raises(ConfigError, match=f"start_frames must be an int >= 1, got {bad!r}"):
            with_start_frames(default.task, bad, "DF")
    with pytest.raises(ConfigError, match="start_frames setting is for the maze tasks, not cube-single"):
        with_start_frames(get_task("cube-single"), 2, "MCTD")
