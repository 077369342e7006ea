"""Episode keys: when two stored episodes are the same episode (issue 41, "keys that cannot drift").

An episode's key is `task|method|setting hash|task id|seed`. The setting hash is a SHA-256 over the
key schema, the task, the method and the episode's whole setting: every planner parameter as
resolved by `build_planner` (defaults included, so changing a default never aliases two settings),
the model's identity (preset, training step and `weights_id`, a hash of its weights) and, on cubes,
the performer's. A record stores that setting as its `params`, so its key is a function of the
record alone (`record_setting_hash`, `live_key`: the store indexes records by it).

A planner parameter added later is absent from the records stored before it existed; they ran
with one value of it (the one that leaves the old behaviour unchanged), which `INTRODUCED` names
per method. `tests/test_keys.py` fails while some parameter that `build_planner` resolves is
neither stored in every committed record nor listed there, so adding a parameter cannot orphan
committed episodes silently. A task's setting that joined the key later is completed the same way
from `TASK_INTRODUCED` (by task-name prefix): the position tasks' guidance J constants
(`eval.cells.guidance_setting`), which every earlier record ran at the point maze's defaults. A change of a planner's code that alters its episodes at unchanged
parameters bumps its `revision`, which joins the setting past 1 (`eval.cells.episode_setting`).
Stores of schema 1 (keys over the parameters that differed from a
hand-kept list of neutral values) were rewritten once by scripts/migrate_stores.py.
"""
from __future__ import annotations

import hashlib
import json

SCHEMA = 2
# method -> {planner parameter added after schema 2: the value every earlier record ran with}.
INTRODUCED: dict[str, dict[str, object]] = {
    "greedy": {"subplans": None},
    **{m: {"goal_frame": "last"} for m in ("diffuser", "diffuser_replanning", "diffuser_random_search",
                                           "diffuser_inpainting", "diffuser_inpainting_replanning")}}
# task-name prefix -> {task setting added after schema 2: the value every earlier record ran with}.
EARLIER_GUIDANCE = {"guidance": {"start_frames": 10, "guidance_start_weight": 20.0, "guidance_tanh_scale": 2.0}}
TASK_INTRODUCED: dict[str, dict[str, object]] = {
    "pointmaze-": EARLIER_GUIDANCE, "antmaze-": EARLIER_GUIDANCE, "visual-pointmaze-": EARLIER_GUIDANCE}


def setting_hash(task: str, method: str, setting: dict) -> str:
    """The stored hash of one setting (planner parameters + model and performer identity)."""
    blob = json.dumps(dict(schema=SCHEMA, task=task, method=method, setting=setting), sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def introduced(task: str, method: str) -> dict:
    """The settings added to `method`'s episodes on `task` since schema 2, at the values earlier ones ran with."""
    by_task = next((v for prefix, v in TASK_INTRODUCED.items() if task.startswith(prefix)), {})
    return dict(by_task, **INTRODUCED.get(method, {}))


def completed(task: str, method: str, params: dict) -> dict:
    """A stored record's setting with the settings added since it ran, at the value it ran with."""
    return dict(introduced(task, method), **params)


def record_setting_hash(record: dict) -> str:
    """The setting hash a record's own fields give, completed with the settings added since it ran
    (`completed`); the store indexes records by it (`live_key`)."""
    return setting_hash(record["task"], record["method"], completed(record["task"], record["method"], record["params"]))


def record_key(task: str, method: str, param_hash: str, task_id: int, seed: int) -> str:
    return f"{task}|{method}|{param_hash}|{task_id}|{seed}"


def live_key(record: dict) -> str:
    """The key a stored record answers to now: recomputed from its own setting (settings added since
    it ran completed by `introduced`) for schema 2; its stored key otherwise (schema 1 records, whose
    models are no longer committed, and records that are not episodes)."""
    if record.get("schema") != SCHEMA:
        return record["key"]
    return record_key(record["task"], record["method"], record_setting_hash(record), record["task_id"],
                      record["seed"])
