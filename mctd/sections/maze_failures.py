"""Where Table 1's failed episodes go: each one re-run with its plan and rollout kept, classified
(`mctd.eval.failures`), one table per maze and column: the MCTD columns (`mctd_failures`) and the
baselines' (`baseline_failures`: Diffuser, Diffuser-Replanning, Diffusion Forcing; a replanning
episode is classified by its first plan), and both on the ant mazes (`ant_failures`: every performer
trial). Table 3's (the visual maze) are classified the same way, on the positions the estimator reads
off the latents (`classify_episode`)."""
from __future__ import annotations

import time
from functools import lru_cache
from pathlib import Path

import torch

from mctd.eval.episodes import run_episode
from mctd.eval.failures import FAILURE_CLASSES, NO_GOAL_SPLIT, classify_failure, failure_counts
from mctd.eval.provenance import write_provenance
from mctd.eval.store import EpisodeStore
from mctd.eval.cells import prepare_cell
from mctd.eval.sweep import run_sweep
from mctd.eval.tables import row, write_table
from mctd.eval.trials import column_label, trial_columns
from mctd.sections.maze import ANT_TRIALS, table_columns
from mctd.sections.paper_table import column_setting
from mctd.tasks import get_task
from mctd.tasks.visual_pointmaze import VisualPointMaze

FAILURES = "failures.jsonl"  # one classified failure per line, keyed as the episode it re-ran
BASELINES = ("diffuser", "diffuser_replanning", "diffusion_forcing")  # the baseline_failures table's methods


def exhausted_without_plan(record: dict) -> bool:
    """A failed episode whose search stopped on simulations and ran its whole budget: no simulation
    ever reached the goal without warping (any one would have stopped it), so its class is
    `no_goal_plan` without re-running it (such searches are the slowest to re-run)."""
    params = record["params"]
    return (not record["success"] and params.get("early_stop", True) and params.get("stop_on") == "simulation"
            and record["searches"] >= params["max_search"])


@lru_cache(maxsize=None)
def measuring_maze(maze: str, frame_stride: int, warp_threshold: float, goal_radius: float):
    """The point maze whose walls measure a visual episode, built once per setting (its geometry is cached on it)."""
    return get_task(f"pointmaze-{maze}", frame_stride=frame_stride, warp_threshold=warp_threshold,
                    goal_radius=goal_radius)


def classify_episode(task, episode: dict) -> dict:
    """The failure class of a failed episode re-run with its trajectory (`run_episode`), by its first
    plan. A visual maze's latents are read as the position estimator reads them (the plan as its
    evaluator does, `plan_positions`; the observed frames' latents for the rollout, mean error ~0.06)
    and measured against the walls of the point maze it shows (evaluation only: the planner never sees
    them), with the visual evaluator's warp threshold and goal radius, so the goal frame is the one
    the visual evaluator found."""
    first = episode["plans"][0]
    if not isinstance(task, VisualPointMaze):
        return classify_failure(task, first["plan"], first["start"], episode["goal"], episode["rollout"])
    plan, start = task.plan_positions(first["plan"], first["start"])
    walls = measuring_maze(task.maze, task.frame_stride, task.warp_threshold, task.goal_radius)
    return classify_failure(walls, plan, start, task.estimate(episode["goal"]), task.estimate(episode["rollout"]))


def unsplit(classified: dict | None) -> bool:
    """A re-run no_goal_plan classification kept before its NO_GOAL_SPLIT was measured (classify again;
    an inferred one, a search that spent its budget, has no plan to split)."""
    return (classified is not None and classified["failure"] == "no_goal_plan" and "goal_past_warp" not in classified
            and not classified.get("inferred"))


def mctd_columns(overrides: dict | None = None) -> list[tuple]:
    """Table 1's MCTD columns (the release's configuration and ours), `overrides` applied."""
    return [c for c in table_columns("table1_pointmaze", overrides=overrides) if c[1] == "mctd"]


def baseline_columns(overrides: dict | None = None) -> list[tuple]:
    """Table 1's Diffuser, Diffuser-Replanning and Diffusion Forcing columns, `overrides` applied."""
    return [c for c in table_columns("table1_pointmaze", overrides=overrides) if c[1] in BASELINES]


def ant_columns(overrides: dict | None = None) -> list[tuple]:
    """The ant tables' MCTD and baseline columns, `overrides` applied, as their performer trials."""
    return trial_columns(mctd_columns(overrides) + baseline_columns(overrides), ANT_TRIALS)


def failure_section(preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
                    overrides: dict | None = None, checkpoints_root: Path | None = None,
                    columns: list[tuple] | None = None, run_missing: bool = True, progress: bool = False,
                    threads: int = 1, table: str = "mctd_failures", task_prefix: str = "pointmaze-") -> list[dict]:
    """Classify every failed episode of `columns` [(label, method, planner overrides)] (default: Table
    1's MCTD columns with `overrides`) in the store in `out_dir`; write `table` (per maze and
    column: the fraction of failures in each class, n = reproduced failures classified) and
    provenance. Classifications are kept in `failures.jsonl`; with `run_missing=False` only those are
    tabulated (nothing re-runs). A re-run that does not fail as the stored episode did is kept with
    `reproduced: false` and counted in no class. After the class shares come NO_GOAL_SPLIT's, each
    over the no_goal_plan failures that measured it (its own n); a no_goal_plan kept before the
    split was measured (`unsplit`) is classified again when `run_missing`. `task_prefix`: the tasks are `<task_prefix><maze>`
    ("visual-pointmaze-": Table 3's, with its columns passed as `columns`; "antmaze-": the ant's, its
    columns as performer-trial columns, `trials.trial_columns`, whose trials pool into one row, and
    `controller` the performer's failure to follow a feasible plan)."""
    torch.set_num_threads(threads)
    t0, out_dir = time.perf_counter(), Path(out_dir)
    columns = mctd_columns(overrides) if columns is None else columns
    store, kept = EpisodeStore(out_dir / "episodes.jsonl"), EpisodeStore(out_dir / FAILURES)
    rows, counts, pooled, loaded = [], {}, {}, {}
    for maze in mazes:
        task_name = f"{task_prefix}{maze}"
        for label, method, params in columns:
            records = run_sweep(store, preset, [task_name], [], task_ids, seeds, checkpoints_root=checkpoints_root,
                                progress=progress, variants=[(label, method, params)], run_missing=False)
            failed = [r for r in records if not r["success"]]
            todo = [r for r in failed if r["key"] not in kept]
            for r in [r for r in todo if exhausted_without_plan(r)] if run_missing else []:
                kept.append(dict(failure="no_goal_plan", goal_frame=None, inferred="whole budget searched", key=r["key"],
                                 task=task_name, task_id=r["task_id"], seed=r["seed"], reproduced=True))
            todo = [r for r in failed if r["key"] not in kept or unsplit(kept.get(r["key"]))]
            if todo and run_missing:  # the column's own cell: its planner and task (an ant's performer trial attached)
                cell = prepare_cell(preset, task_name, label, method, params, checkpoints_root, loaded=loaded)
                for r in todo:
                    ep = run_episode(cell.task, cell.planner, r["task_id"], r["seed"], cell.horizon, keep_trajectory=True)
                    found = classify_episode(cell.task, ep)
                    kept.append(dict(found, key=r["key"], task=task_name, task_id=r["task_id"], seed=r["seed"],
                                     reproduced=not ep["success"]), supersede=True)
            classified = [kept.records[r["key"]] for r in failed if r["key"] in kept]
            counts[f"{maze} {label}"] = dict(failures=len(failed), episodes=len(records), classified=len(classified),
                                             **failure_counts([c for c in classified if c["reproduced"]]))
            column = pooled.setdefault((task_name, column_label(label)), dict(params=params, failed=0, episodes=0, kept=[]))
            column["failed"] += len(failed)
            column["episodes"] += len(records)
            column["kept"] += [c for c in classified if c["reproduced"]]
    for (task_name, label), column in pooled.items():  # an ant column's performer trials pooled
        setting = column_setting(preset, len(task_ids), {k: v for k, v in column["params"].items() if k != "performer_trial"})
        setting += f"; {column['failed']} failed of {column['episodes']} episodes"
        for name in FAILURE_CLASSES:
            share = [float(c["failure"] == name) for c in column["kept"]]
            if share:
                rows.append(row(task_name, label, setting, name, share))
        # NO_GOAL_SPLIT: shares of the no_goal_plan failures that measured it (n = those)
        split = [c for c in column["kept"] if c["failure"] == "no_goal_plan" and "goal_past_warp" in c]
        rows += [row(task_name, label, setting, name, [float(c[name]) for c in split]) for name in NO_GOAL_SPLIT if split]
    write_table(rows, out_dir, table, percent=FAILURE_CLASSES + NO_GOAL_SPLIT)
    write_provenance(out_dir / f"{table}.provenance.json",
                     dict(preset=preset, mazes=mazes, task_ids=task_ids, seeds=seeds,
                          columns=[list(c) for c in columns], run_missing=run_missing),
                     time.perf_counter() - t0, counts=counts)
    return rows
