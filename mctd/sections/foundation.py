"""The foundation section: offline datasets and how good one denoising pass of each checkpoint is."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mctd.checkpoints import get_checkpoint, split_available
from mctd.config import load_preset
from mctd.diffusion.model import PlanDenoiser
from mctd.eval.provenance import write_provenance
from mctd.eval.quality_report import QUALITY_METRICS, quality_rows, run_quality
from mctd.eval.tables import write_table
from mctd.tasks import pointmaze_data


def dataset_summary(preset: str, mazes: list[str], dataset_root: Path | None = None) -> list[dict]:
    """Generate (if needed) each maze's dataset for `preset` and summarise it."""
    p = load_preset(preset)
    out = []
    for maze in mazes:
        rec = pointmaze_data.recipe(maze, episodes=p.data.episodes, seed=p.data.dataset_seed)
        d = pointmaze_data.load_or_generate(rec, dataset_root, progress=False)
        steps = np.linalg.norm(np.diff(d["observations"], axis=1), axis=-1)
        out.append(dict(maze=maze, episodes=rec["episodes"], episode_length=rec["episode_length"],
                        transitions=int(steps.size), mean_step=float(steps.mean()), max_step=float(steps.max())))
    return out


def sample_quality_section(guidance_scales: dict[str, float], mazes: list[str], samples: int, out_dir: Path,
                           train_if_missing: bool = False, checkpoints_root: Path | None = None,
                           dataset_root: Path | None = None, pyramid_slopes: list[int] | None = None
                           ) -> tuple[list[dict], list[str]]:
    """Measure every maze's checkpoint of each preset ({preset: guidance scale of its guided
    samples}); write the table, `samples_<preset>_<maze>[_slope<k>].png` and provenance into `out_dir`.

    Pyramid-sampled (Diffusion-Forcing) checkpoints are measured at each of `pyramid_slopes` (None:
    the checkpoint's own); full-sequence ones (Diffuser) once.

    Returns the tidy rows and the '<preset>/<task>' checkpoints that are missing (reported, not hidden).
    """
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    rows, summaries, missing = [], [], []
    for preset, scale in guidance_scales.items():
        tasks, lacking = split_available(preset, mazes, checkpoints_root, train_if_missing)
        missing += [f"{preset}/{t}" for t in lacking]
        for task in tasks:
            maze = task.split("-")[1]
            ckpt = get_checkpoint(preset, task, checkpoints_root, train_if_missing, dataset_root)
            model = PlanDenoiser.load(ckpt)
            own = [model.pyramid_slope]
            for slope in (pyramid_slopes or own) if model.native_schedule == "pyramid" else own:
                suffix = "" if slope == model.pyramid_slope else f"_slope{slope}"
                summary, plans = run_quality(ckpt, samples, scale, with_plans=True, pyramid_slope=slope, model=model,
                                             figure=str(out_dir / f"samples_{preset}_{maze}{suffix}.png"))
                summaries.append(summary)
                rows += quality_rows(summary, plans)
    write_table(rows, out_dir, "sample_quality", percent=QUALITY_METRICS)
    write_provenance(out_dir / "provenance.json",
                     dict(guidance_scales=guidance_scales, mazes=mazes, samples=samples,
                          pyramid_slopes=pyramid_slopes),
                     time.perf_counter() - t0, summaries=summaries, missing_checkpoints=missing)
    return rows, missing
