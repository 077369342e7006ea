"""Unguided plan validity of one checkpoint under several pyramid scheduling matrices (prints a table).

Each (sampling steps K, slope s) pair is one pyramid, level[m, t] = clip(K + s t - m, 0, K); the
gap between adjacent tokens is s * timesteps / K diffusion steps. Same starts and seeds for every
pair, so the rows differ only in the schedule.

Usage: python experiments/scripts/probe_schedules.py checkpoints/cpu/pointmaze-medium --pairs 50:1 50:3 50:5 50:10 50:50 20:1 20:2 10:1
       [--samples 100] [--eta 1] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.diffusion.sampling import sample_plans, scheduling_matrix
from mctd.eval.sample_quality import sample_task_ids, starts_goals, warp_locations
from mctd.io import write_json
from mctd.tasks import get_task


def probe(model: PlanDenoiser, task, steps: int, slope: int, samples: int, batch: int = 50, eta: float = 0.0) -> dict:
    m = model.with_sampling_steps(steps)
    start, _ = starts_goals(task, sample_task_ids(task, samples))
    gen = torch.Generator().manual_seed(0)
    plans = torch.cat([sample_plans(m, start[i:i + batch], None, 0.0, "pyramid", eta=eta, generator=gen,
                                    pyramid_slope=slope)
                       for i in range(0, samples, batch)]).numpy()
    st = start.numpy()
    warps = warp_locations(plans, st, task.warp_threshold, m.frame_stack)
    return dict(sampling_steps=steps, slope=slope, eta=eta, rows=int(scheduling_matrix("pyramid", m.plan_tokens, steps, slope).shape[0]),
                token_gap_steps=slope * m.schedule.timesteps / steps,
                valid=float(np.mean([task.plan_is_valid(p, s) for p, s in zip(plans, st)])),
                **{k: float(v.mean()) for k, v in warps.items()})


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("checkpoint")
    ap.add_argument("--pairs", nargs="+", default=["50:1", "50:5"], help="K:slope pairs")
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--eta", type=float, default=0.0, help="DDIM eta (0: deterministic, the release's; 1: fresh noise)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    torch.set_num_threads(1)
    model = PlanDenoiser.load(Path(args.checkpoint))
    task = get_task(model.config["task"], frame_stride=model.frame_stride)
    out = []
    print(f"{'K':>4} {'slope':>5} {'rows':>5} {'gap (steps)':>11} {'valid':>6} {'start':>6} {'boundary':>9}")
    for pair in args.pairs:
        k, s = (int(x) for x in pair.split(":"))
        r = probe(model, task, k, s, args.samples, eta=args.eta)
        out.append(r)
        print(f"{k:>4} {s:>5} {r['rows']:>5} {r['token_gap_steps']:>11.0f} {100 * r['valid']:>5.0f}% "
              f"{100 * r['start_warp']:>5.0f}% {100 * r['boundary_warp']:>8.0f}%", flush=True)
    if args.json:
        write_json(Path(args.json), dict(checkpoint=args.checkpoint, step=model.config["step"], samples=args.samples,
                                         eta=args.eta, results=out))


if __name__ == "__main__":
    main()
