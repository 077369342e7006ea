"""Planning benchmark (prints figures; not a test). Medians over plans, every planner in one run.

1. Where sequential MCTD's time goes: time inside the denoiser (every `denoise` call: network,
   guidance gradient, DDIM update) vs everything else (selection, bookkeeping, plan evaluation,
   backpropagation). Target: < 1% outside the denoiser.
2. Planners side by side on the same starts, goals and seeds: median planning seconds and NFE per
   plan, the fraction of plans the evaluator scores > 0 (reach the goal without a warp), and each
   planner's time ratio to sequential MCTD.

Usage: python scripts/bench_planning.py [--preset cpu] [--maze medium] [--plans 10] [--max-search 100]
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch

import mctd.planners.mctd as mctd_module
from mctd.eval.sweep import load_model_and_task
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


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--preset", default="cpu")
    ap.add_argument("--maze", default="medium")
    ap.add_argument("--plans", type=int, default=10)
    ap.add_argument("--max-search", type=int, default=100)
    ap.add_argument("--planners", nargs="+", default=["mctd", "parallel_mctd", "diffusion_forcing"])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--checkpoints", default=None)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model, task = load_model_and_task(args.preset, f"pointmaze-{args.maze}", args.checkpoints)
    print(f"{args.preset} preset, {task.name}, {args.plans} plans, max search {args.max_search}, "
          f"{args.threads} thread(s)")
    shares = overhead_shares(model, task, args.plans, args.max_search)
    print(f"sequential MCTD, share of planning time outside the denoiser: median {100 * statistics.median(shares):.3f}% "
          f"(max {100 * max(shares):.3f}%)")
    rows = {}
    for name in args.planners:
        over = {"max_search": args.max_search} if "mctd" in name else {}
        planner, _, _ = build_planner(name, model, task, over)
        res = [plan_once(planner, task, i) for i in range(args.plans)]
        rows[name] = (statistics.median(r.seconds for r in res), statistics.median(r.nfe for r in res),
                      np.mean([r.value > 0 for r in res]))
    base = rows.get("mctd", next(iter(rows.values())))[0]
    print(f"{'planner':<20} {'median s':>9} {'median NFE':>11} {'reach goal':>11} {'time vs MCTD':>13}")
    for name, (sec, nfe, ok) in rows.items():
        print(f"{name:<20} {sec:>9.3f} {nfe:>11.0f} {100 * ok:>10.0f}% {sec / base:>12.2f}x")


if __name__ == "__main__":
    main()
