"""Benchmark of the foundation (prints figures; not a test). Medians over repeats, one run.

- dataset generation: env steps per second of the navigate recipe (medium, 20 episodes)
- training: samples per second and peak RSS for the cpu preset's model and batch
- denoiser forward latency at batch 1 / 5 / 50 / 200 for the cpu and paper model sizes

Usage: python scripts/bench.py [--repeats 20] [--threads 2] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import resource
import tempfile
import time

import numpy as np
import torch

from mctd.config import load_preset
from mctd.diffusion.schedule import NoiseSchedule
from mctd.diffusion.training import diffusion_forcing_loss
from mctd.diffusion.transformer import DenoiserConfig, DFTransformer
from mctd.eval.profile import median_seconds
from mctd.eval.provenance import machine
from mctd.tasks import pointmaze_data


def bench_generation(episodes: int = 20) -> float:
    rec = pointmaze_data.recipe("medium", episodes=episodes, seed=123)
    with tempfile.TemporaryDirectory() as root:
        t0 = time.perf_counter()
        pointmaze_data.generate(rec, root, progress=False)
        seconds = time.perf_counter() - t0
    return episodes * rec["episode_length"] / seconds


def model_for(preset: str, tokens: int) -> tuple[DFTransformer, int]:
    p = load_preset(preset)
    token_dim = p.data.frame_stack * 2
    return DFTransformer(DenoiserConfig(token_dim=token_dim, **p.denoiser)), token_dim


def bench_training(repeats: int) -> dict:
    p = load_preset("cpu")
    tokens = 1 + 500 // p.data.frame_stride // p.data.frame_stack
    net, k = model_for("cpu", tokens)
    opt = torch.optim.AdamW(net.parameters(), lr=1e-4)
    schedule = NoiseSchedule()
    x0 = torch.randn(p.train.batch_size, tokens, k)
    gen = torch.Generator().manual_seed(0)

    def step():
        loss = diffusion_forcing_loss(net, schedule, x0, p.train, gen)
        opt.zero_grad()
        loss.backward()
        opt.step()

    s = median_seconds(step, repeats)
    return dict(step_seconds=s, samples_per_second=p.train.batch_size / s, batch=p.train.batch_size, tokens=tokens,
                peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def bench_forward(preset: str, tokens: int, repeats: int) -> dict:
    net, k = model_for(preset, tokens)
    net.eval()
    out = {}
    with torch.no_grad():
        for b in (1, 5, 50, 200):
            x, s = torch.randn(b, tokens, k), torch.randint(0, 1000, (b, tokens))
            out[b] = median_seconds(lambda: net(x, s), repeats) * 1000
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    res = dict(machine=machine(), repeats=args.repeats)
    res["generation_steps_per_second"] = bench_generation()
    print(f"dataset generation: {res['generation_steps_per_second']:.0f} env steps/s (medium navigate recipe)")
    res["training"] = bench_training(args.repeats)
    t = res["training"]
    print(f"training (cpu preset, batch {t['batch']}, {t['tokens']} tokens): {t['step_seconds']:.3f} s/step, "
          f"{t['samples_per_second']:.0f} samples/s, peak RSS {t['peak_rss_mb']:.0f} MB")
    for preset, tokens in (("cpu", 11), ("paper", 51)):
        lat = bench_forward(preset, tokens, args.repeats)
        res[f"forward_ms_{preset}"] = lat
        print(f"forward latency, {preset} model ({tokens} tokens): " +
              ", ".join(f"b={b}: {ms:.1f} ms" for b, ms in lat.items()) +
              f"; per-sample throughput b=200 vs b=1: {lat[1] * 200 / lat[200]:.1f}x")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)


if __name__ == "__main__":
    main()
