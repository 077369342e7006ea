"""Notebook 01's ant maze before any planning (issue 38): the regenerated navigate data and the ant
performer measured alone, as one tidy table `ant_alone` (+ the performer reports as JSON).

- the data: each maze's train split (episodes, transitions) and how far the ant's (x, y) moves in one
  env step and in one planned frame (`frame_stride` steps): the scale every ant plan is drawn at;
- the performer (`mctd.eval.ant_performer.performer_report`): held-out subgoals 10 and 50 env steps
  ahead, and its ceiling, the BFS oracle's corridor played as the plan on the 5 tasks.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from mctd.diffusion.checkpoint import weights_id
from mctd.eval.ant_performer import performer_report
from mctd.eval.tables import binomial_row, copy_committed, read_table, row, write_table
from mctd.io import write_json
from mctd.performer.cube_task import performer_recipe
from mctd.performer.training import ant_performer_dir, get_ant_performer, read_recipe
from mctd.tasks import antmaze_data
from mctd.tasks.antmaze_data import fallen

ALONE_FILES = ("ant_alone.csv", "ant_alone.md", "ant_alone.json")
ALONE_PERCENT = ("success", "share of steps fallen over", "share of episodes that fall over",
                 "episodes that end with the ant fallen over")   # metrics printed in %


def data_rows(maze: str, data: dict, rec: dict, frame_stride: int) -> list[dict]:
    """The navigate data of `maze` summarised: its size, the ant's (x, y) step per env step and per
    planned frame (median and 95th percentile, over every transition), and how much of it the ant
    spends fallen over (`antmaze_data.fallen`)."""
    xy, down = data["observations"][..., :2], fallen(data["observations"])
    task, setting = f"antmaze-{maze}", f"{rec['split']} split, expert {rec['expert']}, action noise {rec['action_noise']:g}"
    env_step = np.linalg.norm(np.diff(xy, axis=1), axis=-1).ravel()
    frame = np.linalg.norm(xy[:, frame_stride:] - xy[:, :-frame_stride], axis=-1).ravel()
    one = lambda metric, value: row(task, "navigate data", setting, metric, [value])
    return [one("episodes", xy.shape[0]), one("transitions", env_step.size),
            one("median (x, y) step per env step", np.median(env_step)),
            one("95th percentile (x, y) step per env step", np.percentile(env_step, 95)),
            one(f"median (x, y) step per planned frame ({frame_stride} env steps)", np.median(frame)),
            one("share of steps fallen over", np.mean(down)), one("share of episodes that fall over", np.mean(down.any(axis=1)))]


def performer_rows(report: dict, recipe: str) -> list[dict]:
    """Rows of one `performer_report`: subgoal success 10 and 50 steps ahead (std: binomial standard
    error) and the oracle-plan ceiling (std over the task x seed episodes)."""
    task, rows = f"antmaze-{report['maze']}", []
    for s in report["subgoals"]:
        n, method = s["trials"], f"performer, subgoal {s['ahead']} env steps ahead"
        setting = (f"{recipe} performer step {report['performer_step']}, {n} held-out trials, "
                   f"{s['budget']}x{s['ahead']} steps, radius {s['radius']}")
        rows.append(binomial_row(task, method, setting, s["success"], n))
        rows += [dict(task=task, method=method, setting=setting, metric=metric, mean=s[key], std=0.0, n=n, source="ours")
                 for metric, key in (("median distance to the subgoal at the start", "median_start_distance"),
                                     ("median closest distance reached", "median_closest"))]
    episodes, method = report["oracle"]["episodes"], "performer following the BFS oracle's corridor (its ceiling)"
    setting = f"{recipe} performer step {report['performer_step']}, tasks x seeds, Table 1's episode cap"
    rows.append(row(task, method, setting, "success", [e["success"] for e in episodes]))
    if all("fallen" in e for e in episodes):
        rows.append(row(task, method, setting, "episodes that end with the ant fallen over", [e["fallen"] for e in episodes]))
    return rows


def ant_alone_section(preset: str, mazes: list[str], expert, out_dir: Path, frame_stride: int = 5,
                      measure: bool = True, committed: Path | None = None, checkpoints_root: Path | None = None,
                      train_if_missing: bool = False, dataset_root: Path | None = None, trials: int = 100,
                      seeds: int = 5) -> list[dict]:
    """Measure each maze's navigate data and the ant performer of `preset`'s recipe (`expert`: () -> (policy,
    weights id), called only when measuring); write `ant_alone.{csv,md,json}` into `out_dir`.
    A maze whose performer has no checkpoint (and `train_if_missing` off) gets its data rows only.
    trials: held-out subgoals per distance; seeds: oracle-plan episodes per evaluation task.

    `measure=False` takes the table as measured and committed in the folder `committed` instead
    (copied into `out_dir`; none committed: no rows): measuring loads each maze's navigate data
    (generated if missing, ~15 minutes a maze here) and plays the trials, which a default notebook
    run does not. Measuring re-uses a maze's committed rows when its committed report was measured as
    this one would be (`measured_as`: the data's recipe, the performer's weights, trials, seeds, stride),
    so only a maze whose data or performer changed is measured again."""
    out_dir = Path(out_dir)
    wanted = {f"antmaze-{m}" for m in mazes}
    if not measure:
        if not (Path(committed) / "ant_alone.csv").exists():
            print(f"no ant_alone table committed in {committed}: measure it (notebook 01: measure_ant_alone)")
            return []
        copy_committed(committed, out_dir, ALONE_FILES)
        return [r for r in read_table(out_dir / "ant_alone.csv") if r["task"] in wanted]
    recipe = performer_recipe(preset)
    policy, weights = expert()
    episodes = read_recipe(recipe)[3]   # the data the recipe's performer learns from (None: OGBench's size)
    kept_rows, kept_reports = committed_measurements(committed)
    rows, reports = [], []
    for maze in mazes:
        rec = antmaze_data.recipe(maze, weights, episodes)
        directory = ant_performer_dir(recipe, maze, checkpoints_root)
        if not (directory / "config.json").exists() and train_if_missing:   # trained first, then measured
            get_ant_performer(recipe, maze, lambda: (policy, weights), checkpoints_root, True, dataset_root)
        has_performer = (directory / "config.json").exists()
        measured_as = dict(data=rec, performer=weights_id(directory) if has_performer else None, trials=trials,
                           seeds=seeds, frame_stride=frame_stride)
        if kept_reports.get(maze, {}).get("measured_as") == measured_as:   # measured so already: re-use it
            rows += [r for r in kept_rows if r["task"] == f"antmaze-{maze}"]
            reports.append(kept_reports[maze])
            continue
        rows += data_rows(maze, antmaze_data.load(antmaze_data.generate(rec, policy, dataset_root, progress=False), rec),
                          rec, frame_stride)
        report = dict(maze=maze, measured_as=measured_as)
        if has_performer:
            report.update(performer_report(directory, (policy, weights), dataset_root, trials, seeds, frame_stride, maze=maze),
                          performer=f"performer_{recipe}/antmaze-{maze}")
            rows += performer_rows(report, recipe)
        reports.append(report)
    write_table(rows, out_dir, "ant_alone", percent=ALONE_PERCENT)
    write_json(out_dir / "ant_alone.json", reports)
    return rows


def committed_measurements(committed: Path | None) -> tuple[list[dict], dict[str, dict]]:
    """The committed `ant_alone` rows and its reports by maze (none: nothing to re-use)."""
    if committed is None or not (Path(committed) / "ant_alone.json").exists():
        return [], {}
    reports = json.loads((Path(committed) / "ant_alone.json").read_text())
    return read_table(Path(committed) / "ant_alone.csv"), {r["maze"]: r for r in reports}
