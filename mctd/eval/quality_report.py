"""Run the sample-quality gate on a checkpoint: summary, tidy rows and a figure of samples."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from pathlib import Path

import numpy as np

from mctd.diffusion.model import PlanDenoiser
from mctd.eval.sample_quality import measure
from mctd.eval.tables import row
from mctd.io import atomic_path, commit, write_json
from mctd.tasks import get_task

QUALITY_METRICS = ("valid", "wall_free", "guided_valid", "guided_reach", "start_warp", "boundary_warp", "inside_warp",
                   "shallow_touch")  # the last: plans touching a wall, never deeper than SHALLOW_TOUCH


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
        plot_report(task, out, plans, figure)
    if json_path:
        write_json(Path(json_path), out)
    return (out, plans) if with_plans else out


def weights_digest(checkpoint: Path) -> str:
    """Short SHA-256 of a checkpoint's weights: names one trained model across runs and machines."""
    h = hashlib.sha256()
    with open(Path(checkpoint) / "model.safetensors", "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:16]


MEASURED_BY = ("diffusion", "tasks", "eval/sample_quality.py")  # the code a measurement depends on


def code_digest() -> str:
    """Short SHA-256 of the library code on the measurement path (MEASURED_BY): a cached measurement
    is reused only by the code that made it."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for part in MEASURED_BY:
        for f in sorted((root / part).rglob("*.py")) if (root / part).is_dir() else [root / part]:
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:8]


def cached_quality(checkpoint: Path, model: PlanDenoiser, samples: int, guidance_scale: float, eta: float,
                   seeds: list[int], cache: Path) -> list[tuple[dict, dict]]:
    """run_quality(..., with_plans=True) of each sampling seed, kept in `cache` (a plans .npz, then its
    summary .json as the completion marker, both written atomically) so that an interrupted
    multi-seed measurement resumes where it stopped; the key names the weights (not the path), the
    measuring code and the settings."""
    prefix = f"{weights_digest(checkpoint)}_{code_digest()}_n{samples}_g{guidance_scale:g}_eta{eta:g}"
    return [_cached_seed(checkpoint, model, samples, guidance_scale, eta, seed, Path(cache) / f"{prefix}_seed{seed}")
            for seed in seeds]


def _cached_seed(checkpoint, model, samples, guidance_scale, eta, seed, stem: Path) -> tuple[dict, dict]:
    summary_path, plans_path = stem.with_suffix(".json"), stem.with_suffix(".npz")
    if summary_path.exists() and plans_path.exists():
        with np.load(plans_path) as z:
            return json.loads(summary_path.read_text()), {k: z[k] for k in z.files}
    summary, plans = run_quality(checkpoint, samples, guidance_scale, seed=seed, with_plans=True, model=model,
                                 eta=eta)
    tmp = atomic_path(plans_path)
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **plans)
        commit(tmp, plans_path)
    finally:
        tmp.unlink(missing_ok=True)
    write_json(summary_path, summary)
    return summary, plans


def plot_report(task, summary: dict, plans: dict, path, title_suffix: str = "") -> None:
    """The samples figure of one measurement (run_quality's `figure`, the gate's per-maze figure)."""
    from mctd.eval.plots import plot_samples

    plot_samples(task, plans, str(path),
                 title=f"{task.name}, {summary['preset']} preset, step {summary['step']}{title_suffix}")


def quality_rows(summary: dict, plans: dict, metrics: tuple[str, ...] = QUALITY_METRICS) -> list[dict]:
    """Tidy rows: mean and population std over samples of each 0/1 outcome in `metrics`
    (`summary["seeds"]`, if given, names the sampling seeds whose plans `plans` pools)."""
    setting = f"{summary['preset']} step {summary['step']}, guidance {summary['guidance_scale']:g}"
    if summary.get("pyramid_slope", 1) != 1:
        setting += f", pyramid slope {summary['pyramid_slope']}"
    if summary.get("eta", 0.0):
        setting += f", DDIM eta {summary['eta']:g}"
    if summary.get("sampling_steps") is not None:
        setting += f", {summary['sampling_steps']} DDIM steps"
    if len(summary.get("seeds", ())) > 1:
        setting += f", sampling seeds {seed_span(summary['seeds'])}"
    family = "Diffuser" if summary["preset"].startswith("diffuser") else "Diffusion Forcing"
    return [row(summary["task"], f"{family} sample", setting, m, plans[m]) for m in metrics]


def seed_span(seeds) -> str:
    """'0-9' for a run of consecutive seeds, else '0, 3, 7'."""
    seeds = list(seeds)
    if seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds))
