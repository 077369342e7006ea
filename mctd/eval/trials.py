"""Performer trials (paper Appendix, ant maze: "three trials per task and seed ..., reporting the
maximum success rate").

A column played with `trials` performer trials becomes one column per trial (`trial_columns`; the
trial is a task setting, `performer_trial`, so each is its own episode key). `merge_trials` turns
their records back into the column's two cells, both labelled: the mean over trials of each (task id,
seed) (our cell: what one run of the performer is expected to do) and their best (the paper's).
"""
from __future__ import annotations

import re
from collections import defaultdict

import numpy as np

from mctd.eval.tables import row

TRIAL_MARK = " [performer trial {}]"
FAILURE_METRICS = ("plan reached the goal, performer did not", "plan did not reach the goal",
                   "the ant ended fallen over")   # the last: of every failed episode, whichever plan; ant tasks only
_MARK = re.compile(r" \[performer trial (\d+)\]$")


def best_label(label: str, trials: int) -> str:
    return f"{label} (best of {trials} performer trials)"


def trial_columns(columns: list[tuple], trials: int) -> list[tuple]:
    """Each (label, method, overrides) column as `trials` columns, performer trials 0 .. trials - 1."""
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    return [(label + TRIAL_MARK.format(k + 1), method, dict(o, performer_trial=k))
            for label, method, o in columns for k in range(trials)]


def column_label(label: str) -> str:
    """The column a trial's label belongs to ("MCTD [performer trial 2]" -> "MCTD")."""
    return _MARK.sub("", label)


def failure_split(records: list[dict], setting: dict) -> list[dict]:
    """Where a column's failed episodes go (every performer trial, if any): the share whose last plan reached the goal
    by the plan evaluator (so the performer failed to follow it) and, beside it, the share whose plan
    did not; per (task, column), n = failed episodes (records before `last_plan_value`: left out).
    Where every failed record notes whether the ant fell (`Task.episode_notes`), the share that ended
    fallen over too. `setting`: column label -> its setting text."""
    groups = defaultdict(list)
    for r in records:
        if not r["success"] and "last_plan_value" in r:
            groups[(r["task"], column_label(r["label"]))].append((r["last_plan_value"] > 0, r.get("fallen")))
    out = []
    for (task, label), failed in groups.items():
        reached, fallen = [f[0] for f in failed], [f[1] for f in failed]
        shares = (reached, [not v for v in reached]) + ((fallen,) if None not in fallen else ())
        out += [row(task, label, setting[label], metric, values) for metric, values in zip(FAILURE_METRICS, shares)]
    return out


def merge_trials(records: list[dict], trials: int) -> list[dict]:
    """Records of trial columns -> per (task, column, task id, seed) with all `trials` trials played:
    one record labelled as the column (success: the trials' mean) and one `best_label` (their best)."""
    groups = defaultdict(dict)
    for r in records:
        mark = _MARK.search(r["label"])
        if mark:
            groups[(r["task"], column_label(r["label"]), r["task_id"], r["seed"])][int(mark.group(1))] = r["success"]
    out = []
    for (task, label, task_id, seed), by_trial in groups.items():
        if len(by_trial) == trials:
            values = list(by_trial.values())
            common = dict(task=task, task_id=task_id, seed=seed)
            out += [dict(common, label=label, success=float(np.mean(values))),
                    dict(common, label=best_label(label, trials), success=float(max(values)))]
    return out
