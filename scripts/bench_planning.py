"""Planning benchmark (prints figures; not a test): where MCTD's planning time goes.

Runs seeded MCTD plans and splits wall time into time inside the denoiser (every `denoise` call:
network, guidance gradient, DDIM update) and everything else (selection, expansion bookkeeping,
plan evaluation, backpropagation). Target: < 1% outside the denoiser. Medians over plans.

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


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--preset", default="cpu")
    ap.add_argument("--maze", default="medium")
    ap.add_argument("--plans", type=int, default=10)
    ap.add_argument("--max-search", type=int, default=100)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--checkpoints", default=None)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    model, task = load_model_and_task(args.preset, f"pointmaze-{args.maze}", args.checkpoints)
    planner, _, _ = build_planner("mctd", model, task, {"max_search": args.max_search, "early_stop": False})
    inside = [0.0]
    real_denoise = mctd_module.denoise

    def timed_denoise(*a, **k):
        t0 = time.perf_counter()
        out = real_denoise(*a, **k)
        inside[0] += time.perf_counter() - t0
        return out

    mctd_module.denoise = timed_denoise
    shares, totals, per_search = [], [], []
    for i in range(args.plans):
        task_id = task.task_ids[i % len(task.task_ids)]
        start, goal = task.task_start_goal(task_id)
        inside[0] = 0.0
        res = planner.plan(task, np.concatenate([start, np.zeros(2)]), goal, torch.Generator().manual_seed(i))
        shares.append(1 - inside[0] / res.seconds)
        totals.append(res.seconds)
        per_search.append(res.seconds / res.searches)
    print(f"{args.preset} preset, {task.name}, {args.plans} plans x {args.max_search} searches, {args.threads} thread(s)")
    print(f"planning seconds per plan: median {statistics.median(totals):.2f}; per search {1000 * statistics.median(per_search):.1f} ms")
    print(f"share of planning time outside the denoiser: median {100 * statistics.median(shares):.3f}% "
          f"(max {100 * max(shares):.3f}%)")


if __name__ == "__main__":
    main()
