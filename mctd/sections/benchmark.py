"""Planning benchmark (Fast-MCTD's comparison): every planner on the same episodes, in one run.

Episodes are interleaved (each (task id, seed) runs every planner before the next one starts), so
slow drifts in machine load hit all planners alike. Nothing is resumed from an episode store: a
benchmark's timings must come from one run on one machine.

A planner's model is the one its preset names; a sparse model (frame stride k > 1, each waypoint
held for k env steps) makes MCTD "Sparse MCTD" and P-MCTD "Fast-MCTD" (sparse + parallel), and
the table labels them so. Ratios are of medians, against the first MCTD row of the same maze.
"""
from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np
import torch
import yaml

from mctd.checkpoints import has_checkpoint
from mctd.config import key_values
from mctd.errors import ConfigError
from mctd.eval.episodes import run_episode
from mctd.eval.provenance import write_provenance
from mctd.eval.cells import load_model_and_task
from mctd.eval.tables import row, write_table
from mctd.io import write_json
from mctd.planners.registry import LABELS, build_planner, model_preset
from mctd.sections.maze import table_columns

SPARSE_LABELS = {"mctd": "Sparse MCTD", "parallel_mctd": "Fast-MCTD"}  # Fast-MCTD = sparse + parallel
BENCHMARK_METHODS = ("mctd", "parallel_mctd", "diffusion_forcing", "diffuser")
# Twins of the tree planners on the same episodes: label suffix -> (methods, planner overrides).
# x0 guidance: no backward pass through the denoiser (`sampling.GUIDANCE_GRADIENTS`); early stop on
# simulation: the release's rule, the first goal-reaching simulated plan ends the search
# (`MCTD.stop_on`); eta 1: stochastic DDIM (05_ablations, "DDIM eta"); gradient every 10: one
# backward pass per 10 DDIM steps of a denoise call, the last dJ/dx_t reused in between
# (`MCTD.gradient_every`; on giant 10 was the fastest of 2 / 3 / 5 / 10 / 20 at the same success);
# 15 selections per round (Fast-MCTD only): the fastest of P = 5 / 10 / 15 / 25 on giant (README).
TREE_METHODS = ("mctd", "parallel_mctd")
BENCHMARK_VARIANTS = {
    " + x0 guidance": (TREE_METHODS, {"guidance_gradient": "x0"}),
    " + stop on simulation": (TREE_METHODS, {"stop_on": "simulation"}),
    " + stop on simulation, eta 1": (TREE_METHODS, {"stop_on": "simulation", "eta": 1.0}),
    " + stop on simulation, eta 1, x0 guidance": (TREE_METHODS, {"stop_on": "simulation", "eta": 1.0,
                                                                 "guidance_gradient": "x0"}),
    " + stop on simulation, eta 1, gradient every 10": (TREE_METHODS, {"stop_on": "simulation", "eta": 1.0,
                                                                       "gradient_every": 10}),
    " + stop on simulation, eta 1, gradient every 10, 15 selections per round": (
        ("parallel_mctd",), {"stop_on": "simulation", "eta": 1.0, "gradient_every": 10, "parallel_selections": 15}),
}


def table1_variants() -> dict:
    """Twins of the tree planners at Table 1's MCTD columns' exact settings (`maze.MAZE_TABLES`): the
    04 benchmark's planners, so its timings are of the configurations Table 1 reports."""
    return {f" as Table 1's {label}": ((method,), params) for label, method, params in table_columns("table1_pointmaze")
            if method in TREE_METHODS}


def twin_variants(specs: list[list[str]] | None) -> dict:
    """Ad-hoc twins of the tree planners, [[label, "key=value", ...], ...] (values read as YAML),
    in the form of BENCHMARK_VARIANTS; a bad key is named when its planner is built."""
    out = {}
    for label, *pairs in specs or []:
        overrides = {k: yaml.safe_load(v) for k, v in key_values(pairs, f"twin {label!r}: expected key=value").items()}
        if not overrides:
            raise ConfigError(f"twin {label!r}: give at least one key=value planner parameter")
        out[f" + {label}"] = (TREE_METHODS, overrides)
    return out


def planner_label(method: str, frame_stride: int) -> str:
    if frame_stride > 1 and method in SPARSE_LABELS:
        return f"{SPARSE_LABELS[method]} (k={frame_stride})"
    return LABELS[method] + (f" (k={frame_stride})" if frame_stride > 1 else "")


def planning_benchmark(presets: list[str], mazes: list[str], methods: list[str], task_ids: list[int],
                       seeds: list[int], out_dir: Path, max_search: int = 500, checkpoints_root: Path | None = None,
                       threads: int = 1, variants: dict | None = None, plain: bool = True) -> list[dict]:
    """Run the benchmark, print it, write `planning_benchmark.csv/.md` + provenance; return tidy rows.

    Metrics per (maze, planner): success (mean/std over episodes), planning_seconds and nfe per
    episode (mean/std), their medians, `time_ratio` / `nfe_ratio` (median / MCTD's median) and
    `seconds_per_nfe_ratio` = time_ratio / nfe_ratio (the share of a speed-up that batching buys;
    the rest is fewer network evaluations). `variants` (default BENCHMARK_VARIANTS; {} for none):
    {label suffix: (methods, overrides)}, each listed method runs once more per entry with those
    planner overrides, labelled with the suffix. `plain` False drops the default-configuration run of
    every method that has a variant (a method without one always runs as configured).
    """
    variants = BENCHMARK_VARIANTS if variants is None else variants
    torch.set_num_threads(threads)
    t0, out_dir, rows, skipped, episodes = time.perf_counter(), Path(out_dir), [], [], []
    for maze in mazes:
        task_name = f"pointmaze-{maze}"
        planners, env, added = [], None, set()
        for preset in presets:
            for method in methods:
                mp = model_preset(method, preset, task_name)
                if (method, mp) in added:  # e.g. Diffuser: one twin serves every preset of a lineage
                    continue
                added.add((method, mp))
                if not has_checkpoint(mp, task_name, checkpoints_root):
                    skipped.append(f"{mp}/{task_name}")
                    continue
                model, task = load_model_and_task(mp, task_name, checkpoints_root)
                over = {"max_search": max_search} if "mctd" in method else {}
                label = planner_label(method, model.frame_stride) + (f" [{preset}]" if len(presets) > 1 else "")
                twins = [(suffix, extra) for suffix, (ms, extra) in variants.items() if method in ms]
                twins = [("", {})] * (plain or not twins) + twins
                for suffix, extra in twins:
                    planner, horizon, _ = build_planner(method, model, task, dict(over, **extra))
                    planners.append((label + suffix, method, mp, task, planner, horizon))
                env = env or task.make_env()
        if not planners:
            continue
        first = len(episodes)
        for seed in seeds:
            for task_id in task_ids:
                for label, method, _, task, planner, horizon in planners:
                    rec = run_episode(task, planner, task_id, seed, horizon, env=env)
                    episodes.append(dict(task=task_name, planner=label, method=method, task_id=task_id, seed=seed,
                                         **{k: rec[k] for k in ("success", "planning_seconds", "nfe")}))
        env.close()
        rows += _rows(task_name, planners, episodes[first:])
    if skipped:
        print(f"no checkpoint, skipped: {', '.join(sorted(set(skipped)))}")
    print_benchmark(rows)
    print_paired(episodes)
    write_table(rows, out_dir, "planning_benchmark", percent=("success",))
    write_json(out_dir / "planning_benchmark_episodes.json", episodes)
    write_provenance(out_dir / "planning_benchmark.provenance.json",
                     dict(presets=presets, mazes=mazes, methods=methods, task_ids=task_ids, seeds=seeds,
                          max_search=max_search, threads=threads, plain=plain,
                          variants={k: dict(methods=list(ms), overrides=o) for k, (ms, o) in variants.items()}),
                     time.perf_counter() - t0,
                     missing_checkpoints=sorted(set(skipped)))
    return rows


def _rows(task_name: str, planners, episodes: list[dict]) -> list[dict]:
    """Tidy rows of one maze from its per-episode records (as written to the episodes file)."""
    results = {label: [e for e in episodes if e["planner"] == label] for label, *_ in planners}
    medians = {label: (statistics.median(r["planning_seconds"] for r in results[label]),
                       statistics.median(r["nfe"] for r in results[label])) for label, *_ in planners}
    base = next((medians[label] for label, method, *_ in planners if method == "mctd"), None)
    out = []
    for label, _, preset, *_ in planners:
        recs, (med_s, med_n) = results[label], medians[label]
        add = lambda metric, values: out.append(row(task_name, label, preset, metric, values))  # noqa: E731
        add("success", [r["success"] for r in recs])
        add("planning_seconds", [r["planning_seconds"] for r in recs])
        add("nfe", [r["nfe"] for r in recs])
        add("planning_seconds_median", [med_s])
        add("nfe_median", [med_n])
        if base is not None:
            time_ratio = med_s / base[0] if base[0] else float("nan")
            nfe_ratio = med_n / base[1] if base[1] else float("nan")
            add("time_ratio", [time_ratio])
            add("nfe_ratio", [nfe_ratio])
            if nfe_ratio:  # time_ratio = nfe_ratio x seconds-per-NFE ratio; the last is what batching buys
                add("seconds_per_nfe_ratio", [time_ratio / nfe_ratio])
    return out


def paired_faster(episodes: list[dict], reference: str = "diffuser") -> dict:
    """{(task, planner): (episodes where it planned faster than the task's `reference` method on the
    same (task id, seed), episodes compared)} for every planner of another method."""
    ref = {(e["task"], e["task_id"], e["seed"]): e["planning_seconds"] for e in episodes
           if e["method"] == reference}
    out = {}
    for e in episodes:
        key = (e["task"], e["task_id"], e["seed"])
        if key in ref and e["method"] != reference:
            won, n = out.get((e["task"], e["planner"]), (0, 0))
            out[(e["task"], e["planner"])] = (won + (e["planning_seconds"] < ref[key]), n + 1)
    return out


def print_paired(episodes: list[dict]) -> None:
    for (task, planner), (won, n) in paired_faster(episodes).items():
        print(f"{task:<18} {planner:<28} planned faster than Diffuser in {won} of {n} episodes")


def print_benchmark(rows: list[dict]) -> None:
    """One line per (maze, planner); ratios print as "-" where the run has no sequential MCTD."""
    get = {(r["task"], r["method"], r["metric"]): r["mean"] for r in rows}
    print(f"{'task':<18} {'planner':<28} {'success':>8} {'median s':>9} {'median NFE':>11} {'ms/NFE':>7} "
          f"{'time/MCTD':>10} {'NFE/MCTD':>9} {'s per NFE/MCTD':>15}")
    for task, method in dict.fromkeys((r["task"], r["method"]) for r in rows):
        g = lambda m: get.get((task, method, m), np.nan)  # noqa: E731

        def ratio(metric, width):
            return f"{g(metric):>{width - 1}.2f}x" if (task, method, metric) in get else f"{'-':>{width}}"
        per_nfe = 1e3 * g("planning_seconds_median") / g("nfe_median") if g("nfe_median") else np.nan
        print(f"{task:<18} {method:<28} {100 * g('success'):>7.0f}% {g('planning_seconds_median'):>9.2f} "
              f"{g('nfe_median'):>11.0f} {per_nfe:>7.2f} {ratio('time_ratio', 10)} {ratio('nfe_ratio', 9)} "
              f"{ratio('seconds_per_nfe_ratio', 15)}")
