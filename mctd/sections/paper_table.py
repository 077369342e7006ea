"""One paper table as data: columns (label, method, overrides) x tasks x task ids x seeds, run
(resuming) through the episode store and written as our rows beside the paper's (every section)."""
from __future__ import annotations

import time
from pathlib import Path

from mctd.eval.paper_numbers import paper_rows
from mctd.eval.provenance import write_provenance
from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import checkpoint_steps, cost_rows, missing_models, run_sweep, success_rows
from mctd.eval.tables import cell_text, write_table, write_text
from mctd.eval.trials import FAILURE_METRICS, best_label, column_label, failure_split, merge_trials, trial_columns


def column_setting(preset: str, tasks_per_seed: int, overrides: dict) -> str:
    """The setting column: the preset, the tasks per seed and each planner knob set away from its default."""
    knobs = ", ".join(f"{k}={v}" for k, v in sorted(overrides.items()))
    return f"{preset} preset, {tasks_per_seed} tasks per seed" + (f"; {knobs}" if knobs else "")


def run_table(table: str, columns: list[tuple], preset: str, tasks: list[str], task_ids: list[int], seeds: list[int],
              out_dir: Path, checkpoints_root: Path | None = None, train_if_missing: bool = False,
              progress: bool = True, run_missing: bool = True, provenance: dict | None = None,
              trials: int = 1, split_failures: bool | None = None) -> list[dict]:
    """Run (resuming) one table and write `<table>`, `<table>_layout.md`, `<table>_cost` + provenance.

    `columns` [(label, method, planner overrides)]. Episodes live in one store per output
    directory, so tables that share a column (Diffuser, MCTD) share its episodes. A method without
    a checkpoint for a task is skipped and named in the provenance. `run_missing=False` tabulates
    only the episodes already stored (a partial sweep); `n` then says how many seeds each cell has.
    `provenance`: more entries for the provenance file (e.g. the notebook's maze names). `trials` > 1:
    each column played with that many performer trials (`mctd.eval.trials`; ant tasks), its cell the
    trials' mean and a "best of" cell beside it (the paper's protocol); its cost over every trial.
    `split_failures` (default: with trials, a learned performer's tables): also write `<table>_failures`,
    whether each failed episode's last plan reached the goal (`mctd.eval.trials.failure_split`).
    """
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    store = EpisodeStore(out_dir / "episodes.jsonl")
    played = trial_columns(columns, trials) if trials > 1 else columns
    records = run_sweep(store, preset, tasks, [], task_ids, seeds, None, checkpoints_root, train_if_missing,
                        progress, variants=played, run_missing=run_missing)
    settings = {label: column_setting(preset, len(task_ids), o) for label, _, o in columns}
    if trials > 1:
        for label, _, _ in columns:
            settings[best_label(label, trials)] = f"{settings[label]}; best of {trials} performer trials"
            settings[label] += f"; mean of {trials} performer trials"
        outcomes, costs = merge_trials(records, trials), [dict(r, label=column_label(r["label"])) for r in records]
    else:
        outcomes, costs = records, records
    rows = [dict(r, setting=settings[r["method"]]) for r in success_rows(outcomes, "", task_ids)]
    rows += paper_rows(table, tasks, [label for label, _, _ in columns])
    write_table(rows, out_dir, table, percent=("success",))
    write_text(out_dir / f"{table}_layout.md", paper_layout(rows))
    write_table([dict(r, setting=settings[r["method"]]) for r in cost_rows(costs, "")], out_dir, f"{table}_cost")
    if trials > 1 if split_failures is None else split_failures:  # did the plan or the performer fail?
        write_table(failure_split(records, settings), out_dir, f"{table}_failures", percent=FAILURE_METRICS)
    used = sorted({m for _, m, _ in columns})
    write_provenance(out_dir / f"{table}.provenance.json",
                     dict(table=table, preset=preset, **(provenance or {}), columns=[list(c) for c in columns],
                          task_ids=task_ids, seeds=seeds, run_missing=run_missing,
                          **({"performer_trials": trials} if trials > 1 else {})), time.perf_counter() - t0,
                     episodes=len(records), checkpoint_steps=checkpoint_steps(records),
                     missing_checkpoints=[] if train_if_missing else missing_models(preset, tasks, used,
                                                                                     checkpoints_root))
    return rows


def failure_markdown(out_dir: Path, table: str) -> str:
    """`<table>_failures.md` as run_table wrote it (split_failures), or a line saying it has no rows yet."""
    path = Path(out_dir) / f"{table}_failures.md"
    text = path.read_text() if path.exists() else ""
    return text if text.count("\n") > 2 else "no failed episodes with a recorded last plan yet"


def paper_layout(rows: list[dict]) -> str:
    """A success table laid out as the paper prints Table 1, for reading: a row per column (method),
    for each maze our cell beside the paper's, "mean ± std (n)" in %, "—" where there is none."""
    cells = {(r["task"], r["method"], r["source"]): r for r in rows if r["metric"] == "success"}
    tasks = list(dict.fromkeys(r["task"] for r in rows))
    methods = list(dict.fromkeys(r["method"] for r in rows if r["source"] == "ours"))
    methods += [m for m in dict.fromkeys(r["method"] for r in rows) if m not in methods]
    head = [f"{t.removeprefix('visual-').partition('-')[2]} ({src})" for t in tasks for src in ("ours", "paper")]
    lines = ["| method | " + " | ".join(head) + " |", "|---" * (len(head) + 1) + "|"]
    for m in methods:
        out = [cell_text(cells.get((t, m, src))) for t in tasks for src in ("ours", "paper")]
        lines.append(f"| {m} | " + " | ".join(out) + " |")
    return "\n".join(lines) + "\n"
