"""The foundation gate: is one denoising pass of each maze's shipped checkpoint good enough to plan with?

The gate (foundation issue, "Measured, not assumed"): of 100 unguided full-horizon samples from
the shipped checkpoint, the fraction that is valid (no warp, no wall touched) must reach
GATE_TARGETS. GATE_CHECKPOINTS names, per maze, the committed checkpoint that comes closest, and
GATE_ETA the DDIM eta it is sampled with (eta 1 is where every one of them does best; the release
samples at 0). A single 100-plan reading has a standard error of ~4 points and two sampling seeds
of one checkpoint were seen 11 points apart, so the verdict pools the same 100 starts under each of
GATE_SEEDS' sampling noises (1000 plans: a standard error under 1.3 points) and every seed's own
100-plan reading is reported beside it (`valid_per_seed`; seed 0 is the single reading). Each
verdict also gives `shallow_touch`: the plans that fail only by touching a wall less than half a
unit deep (a cut corner).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mctd.checkpoints import get_checkpoint
from mctd.diffusion.model import PlanDenoiser
from mctd.errors import ConfigError, choice
from mctd.eval.provenance import write_provenance
from mctd.eval.quality_report import QUALITY_METRICS, cached_quality, plot_report, quality_rows
from mctd.eval.tables import row, write_table
from mctd.io import cache_dir
from mctd.tasks import get_task

GATE_TARGETS = {"medium": 0.90, "large": 0.80, "giant": 0.80}   # valid unguided fraction
GATE_CHECKPOINTS = {"medium": "cpu_unet_long", "large": "cpu_unet_36k",
                    "giant": "cpu_unet_low_lr_ema_snr100"}  # committed presets, best measured
GATE_ETA = 1.0
GATE_SEEDS = tuple(range(10))  # sampling-noise seeds pooled per maze (fixed before the pooled gate's first run)


def gate_section(checkpoints: dict[str, str], samples: int, out_dir: Path, eta: float = GATE_ETA,
                 guidance_scale: float = 1.0, train_if_missing: bool = False,
                 checkpoints_root: Path | None = None, dataset_root: Path | None = None,
                 seeds=GATE_SEEDS, cache: Path | None = None) -> tuple[list[dict], list[dict]]:
    """Measure each maze's checkpoint ({maze: preset}; a maze without a target is refused before
    any is measured) at DDIM `eta`, `samples` starts under each sampling seed in `seeds`; write
    `gate.{csv,md}`, `gate_samples_<maze>.png` (the first seed's plans) and `gate_provenance.json`
    into `out_dir`. Each (checkpoint, seed) measurement is kept in `cache` (default: the user cache's
    `gate/`), so a killed run resumes and seeds can be measured by parallel runs.

    Returns the tidy rows and one verdict per maze: preset, step, valid (pooled over the seeds),
    valid_per_seed, wall_free, shallow_touch, target and whether it is met."""
    unknown = [m for m in checkpoints if m not in GATE_TARGETS]
    if unknown:  # refused before anything is measured
        raise choice("gate maze", unknown[0], GATE_TARGETS)
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ConfigError(f"gate seeds must be distinct and at least one, got {seeds}")
    cache = Path(cache) if cache is not None else cache_dir() / "gate"
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    rows, verdicts, summaries = [], [], []
    for maze, preset in checkpoints.items():
        ckpt = get_checkpoint(preset, f"pointmaze-{maze}", checkpoints_root, train_if_missing, dataset_root)
        model = PlanDenoiser.load(ckpt)
        per_seed = cached_quality(ckpt, model, samples, guidance_scale, eta, seeds, cache)
        summaries += [s for s, _ in per_seed]
        pooled = {k: np.concatenate([p[k] for _, p in per_seed]) for k in per_seed[0][1]}
        first = per_seed[0][0]
        plot_report(get_task(model.config["task"], frame_stride=model.frame_stride), first, per_seed[0][1],
                    out_dir / f"gate_samples_{maze}.png", f", sampling seed {first['seed']}")
        by_seed = [float(p["valid"].mean()) for _, p in per_seed]
        rows += quality_rows(dict(first, seeds=seeds), pooled)
        rows.append(row(rows[-1]["task"], rows[-1]["method"], rows[-1]["setting"], "valid_per_seed", by_seed))
        target, valid = GATE_TARGETS[maze], float(pooled["valid"].mean())
        verdicts.append(dict(maze=maze, preset=preset, step=first["step"], eta=eta, samples=samples, seeds=seeds,
                             valid=valid, valid_per_seed=by_seed, wall_free=float(pooled["wall_free"].mean()),
                             shallow_touch=float(pooled["shallow_touch"].mean()), target=target,
                             met=valid >= target))
    write_table(rows, out_dir, "gate", percent=QUALITY_METRICS + ("valid_per_seed",))
    write_provenance(out_dir / "gate_provenance.json",
                     dict(checkpoints=checkpoints, samples=samples, eta=eta, guidance_scale=guidance_scale,
                          seeds=seeds),
                     time.perf_counter() - t0, verdicts=verdicts, summaries=summaries,
                     measured_seconds=round(sum(s["seconds"] for s in summaries), 1))  # wall_seconds: this call,
    # cached seeds included; measured_seconds: the sampling time of every seed when it was measured
    return rows, verdicts

