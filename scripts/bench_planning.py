"""Planning benchmark (prints figures; not a test). Medians over plans, every planner in one run.

1. Where sequential MCTD's time goes: time inside the denoiser (every `denoise` call: network,
   guidance gradient, DDIM update) vs everything else (selection, bookkeeping, plan evaluation,
   backpropagation). Target: < 1% outside the denoiser.
2. `mctd.sections.benchmark.planning_benchmark`: every planner on the same episodes (tasks x seeds),
   interleaved, in one run: success, median planning seconds and NFE per episode, and the ratio of
   each to sequential MCTD; written to <out>/planning_benchmark.csv (+ .md, provenance).

Usage: python scripts/bench_planning.py [--presets cpu] [--mazes medium large giant] [--seeds 0 1]
       [--variants NAME ...] [--no-plain] [--twin NAME KEY=VALUE ... (more twins: repeat --twin)]
       [--table1]   (04's benchmark: the tree planners at Table 1's three MCTD columns only)
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import torch

import mctd.planners.mctd as mctd_module
from mctd.errors import ConfigError
from mctd.sections.benchmark import (BENCHMARK_METHODS, BENCHMARK_VARIANTS, planning_benchmark, table1_variants,
                                     twin_variants)
from mctd.eval.cells import load_model_and_task
from mctd.planners.registry import build_planner


def plan_once(planner, task, i):
    """Plan from task (i mod 5)'s start to its goal with seed i."""
    start, goal = task.task_start_goal(task.task_ids[i % len(task.task_ids)])
    return planner.plan(task, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(i))


def overhead_shares(model, task, n, max_search) -> list[float]:
    """Per plan, the share of sequential MCTD's planning time spent outside `denoise`."""
    planner, _, _ = build_planner("mctd", model, task, {"max_search": max_search, "early_stop": False})
    inside = [0.0]
    real = mctd_module.denoise

    def timed(*a, **k):
        t0 = time.perf_counter()
        out = real(*a, **k)
        inside[0] += time.perf_counter() - t0
        return out

    mctd_module.denoise = timed
    shares = []
    try:
        for i in range(n):
            inside[0] = 0.0
            res = plan_once(planner, task, i)
            shares.append(1 - inside[0] / res.seconds)
    finally:
        mctd_module.denoise = real
    return shares


def pick_variants(names: list[str]) -> dict:
    """BENCHMARK_VARIANTS entries by name (their suffix without " + ")."""
    by_name = {k.strip(" +"): k for k in BENCHMARK_VARIANTS}
    for name in names:
        if name not in by_name:
            raise SystemExit(f"unknown variant {name!r}; valid choices: {', '.join(by_name)}")
    return {by_name[n]: BENCHMARK_VARIANTS[by_name[n]] for n in names}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--presets", nargs="+", default=["cpu"], help="model presets (Diffuser methods use diffuser_<preset>)")
    ap.add_argument("--mazes", nargs="+", default=["medium", "large", "giant"])
    ap.add_argument("--methods", nargs="+", default=list(BENCHMARK_METHODS))
    ap.add_argument("--task-ids", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    ap.add_argument("--variants", nargs="*", default=[k.strip(" +") for k in BENCHMARK_VARIANTS],
                    help="twin planners to add (none: pass the flag alone); choices: "
                         + "; ".join(k.strip(" +") for k in BENCHMARK_VARIANTS))
    ap.add_argument("--twin", nargs="+", action="append", metavar="NAME KEY=VALUE",
                    help="an ad-hoc twin of the tree planners: its label and planner parameters")
    ap.add_argument("--no-plain", action="store_true",
                    help="skip the default-configuration run of the planners that have --variants twins")
    ap.add_argument("--table1", action="store_true",
                    help="plan the tree planners as Table 1's MCTD columns only (notebook 04's benchmark)")
    ap.add_argument("--max-search", type=int, default=500)
    ap.add_argument("--overhead-plans", type=int, default=5, help="plans for the outside-the-denoiser share (0: skip)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--checkpoints", default=None)
    ap.add_argument("--out", default="runs/benchmarks")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    try:
        variants = table1_variants() if args.table1 else {**pick_variants(args.variants), **twin_variants(args.twin)}
    except ConfigError as e:
        raise SystemExit(str(e)) from None
    if args.overhead_plans:
        model, task = load_model_and_task(args.presets[0], f"pointmaze-{args.mazes[0]}", args.checkpoints)
        shares = overhead_shares(model, task, args.overhead_plans, min(args.max_search, 100))
        print(f"{args.presets[0]} preset, {task.name}: share of sequential MCTD's planning time outside the "
              f"denoiser: median {100 * statistics.median(shares):.3f}% (max {100 * max(shares):.3f}%)")
    planning_benchmark(args.presets, args.mazes, args.methods, args.task_ids, args.seeds, Path(args.out),
                       args.max_search, args.checkpoints, args.threads, variants,
                       plain=not (args.no_plain or args.table1))


if __name__ == "__main__":
    main()
