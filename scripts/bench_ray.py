"""Episodes per minute: the sequential sweep against Ray with 1 and 2 workers, on the same episodes
(issue 39; prints figures, not a test). Each mode plays every episode into a fresh store; each Ray
mode starts its own local Ray instance, so its wall time holds Ray's start and each worker's model
loading, which a long sweep pays once.

Usage: python scripts/bench_ray.py [--preset cpu] [--task pointmaze-medium] [--method diffusion_forcing]
       [--seeds 0 1] [--workers 1 2] [--out runs/benchmarks/ray]
Run it alone on the machine: the ratios are of wall times of one run.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import ray

from mctd.eval import ray_pool
from mctd.eval.executor import Executor
from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import run_sweep
from mctd.io import write_json

SAME = ("success", "steps", "nfe", "searches")


def play(executor: Executor, a, store: Path) -> tuple[float, float, list[dict]]:
    """(wall seconds, seconds to a ready pool, records) of one mode."""
    t0 = time.perf_counter()
    ready = 0.0
    if executor.kind == "ray":
        ray_pool.start_ray(cpus=executor.workers)
        ray.get([w.ready.remote() for w in ray_pool.worker_pool(executor, "cpu")])
        ready = time.perf_counter() - t0
    records = run_sweep(EpisodeStore(store), a.preset, [a.task], [a.method], a.task_ids, a.seeds, progress=False,
                        executor=executor)
    wall = time.perf_counter() - t0
    if executor.kind == "ray":
        ray_pool.stop()
    return wall, ready, records


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="cpu")
    ap.add_argument("--task", default="pointmaze-medium")
    ap.add_argument("--method", default="diffusion_forcing")
    ap.add_argument("--task-ids", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    ap.add_argument("--workers", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--out", default="runs/benchmarks/ray")
    a = ap.parse_args()
    modes = [("sequential", Executor())] + [(f"ray, {n} worker{'s' * (n > 1)}", Executor("ray", workers=n))
                                            for n in a.workers]
    results, reference = [], None
    with tempfile.TemporaryDirectory() as tmp:
        for name, executor in modes:
            wall, ready, records = play(executor, a, Path(tmp) / f"{len(results)}.jsonl")
            outcome = {r["key"]: tuple(r[k] for k in SAME) for r in records}
            reference = reference or outcome
            playing = sum(r["episode_seconds"] for r in records)
            results.append(dict(mode=name, episodes=len(records), wall_seconds=round(wall, 1),
                                pool_ready_seconds=round(ready, 1), episodes_per_minute=round(60 * len(records) / wall, 2),
                                episode_seconds_sum=round(playing, 1), same_outcomes=outcome == reference))
    base = results[0]
    print(f"{a.method} on {a.task} ({a.preset}): {base['episodes']} episodes per mode")
    print("| mode | wall s | pool ready s | episodes / min | x sequential | overhead s / episode | same records |")
    print("|---|---|---|---|---|---|---|")
    for r in results:
        r["speedup"] = round(base["wall_seconds"] / r["wall_seconds"], 2)
        workers = 1 if r is base else int(r["mode"].split(", ")[1].split()[0])
        # wall beyond the episodes' own time shared over the workers, per episode
        r["overhead_per_episode"] = round((r["wall_seconds"] - r["episode_seconds_sum"] / workers) / r["episodes"], 2)
        print(f"| {r['mode']} | {r['wall_seconds']} | {r['pool_ready_seconds']} | {r['episodes_per_minute']} | "
              f"{r['speedup']} | {r['overhead_per_episode']} | {r['same_outcomes']} |")
    write_json(Path(a.out) / "bench_ray.json", dict(args=vars(a), results=results))
    print(json.dumps(dict(out=str(Path(a.out) / "bench_ray.json"))))


if __name__ == "__main__":
    main()
