"""Planning speed on the canonical models (issue 40; prints figures, not a test). Three parts, one run:

1. The denoiser's forward by batch size against plain matrix products of its layers' shapes
   (`mctd.eval.profile.forward_efficiency`; target: >= 60 % of their FLOP rate at batch >= 50).
2. Where Table 1's Fast-MCTD spends its planning time, by phase (`mctd.eval.profile.profile_plans`:
   forward, guidance gradient, DDIM update, decoding and evaluation, tree bookkeeping, the rest;
   target: tree < 5 %), on the first plan of each benchmark episode.
3. Table 1's Fast-MCTD (its exact column settings) and Diffuser's one sample on the same episodes,
   interleaved (`mctd.sections.benchmark.planning_benchmark`): success and median planning seconds,
   and each Fast-MCTD's median as a ratio of Diffuser's (target: <= 1 at >= 90 % success).

Usage: python scripts/bench_speed.py [--maze giant] [--presets cpu ...] [--seeds 0 1] [--parts 1 2 3]
       [--checkpoints DIR] [--batches 1 5 25 50 100] [--out runs/benchmarks/speed]
Part 1 measures arithmetic rates: run it alone on the machine; parts 2-3 are ratios within one run.
"""
from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import torch

from mctd.eval.profile import PHASES, forward_efficiency, profile_plans
from mctd.eval.cells import load_model_and_task
from mctd.io import write_json
from mctd.planners.registry import build_planner, model_preset
from mctd.sections.benchmark import planning_benchmark
from mctd.sections.maze import FAST_MCTD

FAST_LABEL = " (Table 1)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maze", default="giant", choices=("medium", "large", "giant"))
    ap.add_argument("--presets", nargs="+", default=["cpu"], help="planning models (their `tasks:` mapping applies)")
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    ap.add_argument("--task-ids", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    ap.add_argument("--batches", nargs="+", type=int, default=[1, 5, 25, 50, 100])
    ap.add_argument("--checkpoints", default=None, help="checkpoint root (default: the committed checkpoints/)")
    ap.add_argument("--parts", nargs="+", type=int, default=[1, 2, 3], choices=(1, 2, 3))
    ap.add_argument("--out", default="runs/benchmarks/speed")
    a = ap.parse_args()
    torch.set_num_threads(1)
    task_name, out = f"pointmaze-{a.maze}", Path(a.out)
    report, ratios = {}, {}
    models = {p: load_model_and_task(model_preset("mctd", p, task_name), task_name, a.checkpoints) for p in a.presets}
    if 1 in a.parts:
        print("1. forward against same-shape matrix products (median of 20; one thread)")
        print(f"{'model':<30} {'batch':>5} {'forward ms':>11} {'GFLOP/s':>8} {'matmul GFLOP/s':>15} {'share':>6}")
        for preset, (model, _) in models.items():
            rows = report.setdefault(preset, {})["forward"] = [forward_efficiency(model, b) for b in a.batches]
            for r in rows:
                print(f"{preset:<30} {r['batch']:>5} {r['forward_ms']:>11.2f} {r['forward_gflops']:>8.1f} "
                      f"{r['gemm_gflops']:>15.1f} {100 * r['efficiency']:>5.0f}%", flush=True)
    if 2 in a.parts:
        print(f"\n2. Table 1's Fast-MCTD by phase, {task_name}, {len(a.seeds) * len(a.task_ids)} plans each")
        print(f"{'model':<30} {'median s':>9} " + " ".join(f"{p:>10}" for p in PHASES))
        for preset, (model, task) in models.items():
            planner, _, _ = build_planner("parallel_mctd", model, task, FAST_MCTD)
            p = report.setdefault(preset, {})["profile"] = profile_plans(
                planner, task, [(i, s) for s in a.seeds for i in a.task_ids])
            print(f"{preset:<30} {statistics.median(p['wall_seconds']):>9.2f} "
                  + " ".join(f"{100 * p['share'][k]:>9.1f}%" for k in PHASES))
            print(f"{'':<30} forward ms by batch: "
                  + ", ".join(f"b={b}: {ms:.1f} ({p['forward_calls_by_batch'][b]} calls)"
                              for b, ms in p["forward_ms_by_batch"].items()), flush=True)
    if 3 in a.parts:
        print("\n3. Table 1's Fast-MCTD against Diffuser's one sample, same episodes")
        rows = planning_benchmark(a.presets, [a.maze], ["parallel_mctd", "diffuser"], a.task_ids, a.seeds, out,
                                  checkpoints_root=a.checkpoints,
                                  variants={FAST_LABEL: (("parallel_mctd",), FAST_MCTD)}, plain=False)
        medians = {r["method"]: r["mean"] for r in rows if r["metric"] == "planning_seconds_median"}
        diffuser = next(v for k, v in medians.items() if k.startswith("Diffuser"))
        ratios = {k: v / diffuser for k, v in medians.items()}
        for label, ratio in ratios.items():
            if label.endswith(FAST_LABEL):
                print(f"{label:<45} median planning time / Diffuser's: {ratio:.2f}x")
    write_json(out / f"speed_report_parts{''.join(map(str, a.parts))}.json",
               dict(args=vars(a), models=report, ratios=ratios))


if __name__ == "__main__":
    main()
