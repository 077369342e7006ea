"""Run the sample-quality gate on a checkpoint: summary, tidy rows and a figure of samples."""
from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from mctd.diffusion.model import PlanDenoiser
from mctd.eval.sample_quality import measure
from mctd.eval.tables import row
from mctd.io import write_json
from mctd.tasks import get_task

QUALITY_METRICS = ("valid", "wall_free", "guided_valid", "guided_reach", "start_warp", "boundary_warp", "inside_warp")
GATE_METRICS = QUALITY_METRICS + ("shallow_touch",)  # + plans touching a wall < SHALLOW_TOUCH deep


def run_quality(checkpoint: Path, samples: int = 100, guidance_scale: float = 1.0,
                figure: str | None = None, json_path: str | None = None, seed: int = 0,
                with_plans: bool = False, pyramid_slope: int | None = None, model: PlanDenoiser | None = None,
                eta: float = 0.0, sampling_steps: int | None = None):
    """Measure a checkpoint; return its summary dict (and the per-sample plans if asked).
    `model`: the checkpoint already loaded (callers measuring it several times); `sampling_steps`:
    DDIM steps K (None: the checkpoint's); `seed`: the sampling noise (the starts stay the tasks')."""
    model = model or PlanDenoiser.load(checkpoint)
    if sampling_steps is not None:
        model = model.with_sampling_steps(sampling_steps)
    task = get_task(model.config["task"], frame_stride=model.frame_stride)
    pyramid_slope = model.pyramid_slope if pyramid_slope is None else pyramid_slope
    t0 = time.perf_counter()
    report, plans = measure(task, model, samples, guidance_scale, seed, pyramid_slope=pyramid_slope, eta=eta)
    out = dict(dataclasses.asdict(report), checkpoint=str(checkpoint), preset=model.config["preset"],
               step=model.config["step"], train_seconds=model.config.get("train_seconds"),
               seconds=round(time.perf_counter() - t0, 1), warp_threshold=task.warp_threshold,
               goal_radius=task.goal_radius, seed=seed, pyramid_slope=pyramid_slope, eta=eta,
               sampling_steps=sampling_steps)  # None: the checkpoint's schedule
    if figure:
        from mctd.eval.plots import plot_samples

        plot_samples(task, plans, figure, title=f"{task.name}, {out['preset']} preset, step {out['step']}")
    if json_path:
        write_json(Path(json_path), out)
    return (out, plans) if with_plans else out


def quality_rows(summary: dict, plans: dict, metrics: tuple[str, ...] = QUALITY_METRICS) -> list[dict]:
    """Tidy rows: mean and population std over samples of each 0/1 outcome in `metrics`."""
    setting = f"{summary['preset']} step {summary['step']}, guidance {summary['guidance_scale']:g}"
    if summary.get("pyramid_slope", 1) != 1:
        setting += f", pyramid slope {summary['pyramid_slope']}"
    if summary.get("eta", 0.0):
        setting += f", DDIM eta {summary['eta']:g}"
    if summary.get("sampling_steps") is not None:
        setting += f", {summary['sampling_steps']} DDIM steps"
    family = "Diffuser" if summary["preset"].startswith("diffuser") else "Diffusion Forcing"
    return [row(summary["task"], f"{family} sample", setting, m, plans[m]) for m in metrics]
