"""Run the sample-quality gate on a checkpoint, with a figure of samples drawn on the maze."""
from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from mctd.diffusion.model import PlanDenoiser
from mctd.eval.sample_quality import measure
from mctd.io import write_json
from mctd.tasks import get_task


def run_quality(checkpoint: Path, samples: int = 100, guidance_scale: float = 1.0,
                figure: str | None = None, json_path: str | None = None, seed: int = 0) -> dict:
    model = PlanDenoiser.load(checkpoint)
    task = get_task(model.config["task"], frame_stride=model.frame_stride)
    t0 = time.perf_counter()
    report, plans = measure(task, model, samples, guidance_scale, seed)
    out = dict(dataclasses.asdict(report), checkpoint=str(checkpoint), step=model.config["step"],
               train_seconds=model.config.get("train_seconds"), seconds=round(time.perf_counter() - t0, 1),
               warp_threshold=task.warp_threshold, goal_radius=task.goal_radius, seed=seed)
    if figure:
        from mctd.eval.plots import plot_samples

        plot_samples(task, plans, figure, title=f"{task.name}, step {model.config['step']}")
    if json_path:
        write_json(Path(json_path), out)
    return out
