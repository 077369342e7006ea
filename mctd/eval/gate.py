"""The foundation gate: is one denoising pass of each maze's shipped checkpoint good enough to plan with?

The gate (foundation issue, "Measured, not assumed"): of 100 unguided full-horizon samples from
the shipped checkpoint, the fraction that is valid (no warp, no wall touched) must reach
GATE_TARGETS. GATE_CHECKPOINTS names, per maze, the committed checkpoint that comes closest, and
GATE_ETA the DDIM eta it is sampled with (eta 1 is where every one of them does best; the release
samples at 0). Each verdict also gives `shallow_touch`: the plans that fail only by touching a wall
less than half a unit deep (a cut corner).
"""
from __future__ import annotations

import time
from pathlib import Path

from mctd.checkpoints import get_checkpoint
from mctd.errors import choice
from mctd.eval.provenance import write_provenance
from mctd.eval.quality_report import GATE_METRICS, quality_rows, run_quality
from mctd.eval.tables import write_table

GATE_TARGETS = {"medium": 0.90, "large": 0.80, "giant": 0.80}   # valid unguided fraction
GATE_CHECKPOINTS = {"medium": "cpu_unet_long", "large": "cpu_unet_36k",
                    "giant": "cpu_unet_low_lr_ema_snr100"}  # committed presets, best measured
GATE_ETA = 1.0


def gate_section(checkpoints: dict[str, str], samples: int, out_dir: Path, eta: float = GATE_ETA,
                 guidance_scale: float = 1.0, train_if_missing: bool = False,
                 checkpoints_root: Path | None = None, dataset_root: Path | None = None
                 ) -> tuple[list[dict], list[dict]]:
    """Measure each maze's checkpoint ({maze: preset}; a maze without a target is refused before
    any is measured) at DDIM `eta`; write `gate.{csv,md}`,
    `gate_samples_<maze>.png` and `gate_provenance.json` into `out_dir`.

    Returns the tidy rows and one verdict per maze: preset, step, valid, wall_free, shallow_touch,
    target and whether it is met."""
    unknown = [m for m in checkpoints if m not in GATE_TARGETS]
    if unknown:  # refused before anything is measured
        raise choice("gate maze", unknown[0], GATE_TARGETS)
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    rows, verdicts, summaries = [], [], []
    for maze, preset in checkpoints.items():
        ckpt = get_checkpoint(preset, f"pointmaze-{maze}", checkpoints_root, train_if_missing, dataset_root)
        summary, plans = run_quality(ckpt, samples, guidance_scale, with_plans=True, eta=eta,
                                     figure=str(out_dir / f"gate_samples_{maze}.png"))
        summaries.append(summary)
        rows += quality_rows(summary, plans, GATE_METRICS)
        target = GATE_TARGETS[maze]
        verdicts.append(dict(maze=maze, preset=preset, step=summary["step"], eta=eta, samples=samples,
                             valid=summary["valid"], wall_free=summary["wall_free"],
                             shallow_touch=summary["shallow_touch"], target=target,
                             met=summary["valid"] >= target))
    write_table(rows, out_dir, "gate", percent=GATE_METRICS)
    write_provenance(out_dir / "gate_provenance.json",
                     dict(checkpoints=checkpoints, samples=samples, eta=eta, guidance_scale=guidance_scale),
                     time.perf_counter() - t0, verdicts=verdicts, summaries=summaries)
    return rows, verdicts
