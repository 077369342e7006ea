"""Section 5.4, the visual point maze: Table 3's columns, our rows beside the paper's.

Planners and their settings are the point maze's (`sections.maze`): the same Table 1 MCTD (the
tree planners' default), the same sparse models, here trained on latents. The appendix's guidance
set for both MCTD columns, {0, 0.1, 0.5, 1, 2}, is the tree planners' default set (tested).
"""
from __future__ import annotations

from pathlib import Path

from mctd.errors import choice
from mctd.sections.maze import FAST_MCTD, RELEASE_MCTD
from mctd.sections.paper_table import run_table

VISUAL_GUIDANCE = (0.0, 0.1, 0.5, 1.0, 2.0)  # appendix "Guidance Scales", MCTD and MCTD-Replanning
TABLE3_COLUMNS = [
    ("Diffuser", "diffuser", {}), ("Diffuser-Replanning", "diffuser_replanning", {}),
    ("Diffusion Forcing", "diffusion_forcing", {}),
    ("MCTD", "mctd", RELEASE_MCTD), ("MCTD-Replanning", "mctd_replanning", RELEASE_MCTD),
    ("Fast-MCTD (tuned)", "parallel_mctd", FAST_MCTD)]


def table3(preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
           methods: list[str] | None = None, checkpoints_root: Path | None = None, train_if_missing: bool = False,
           progress: bool = True, run_missing: bool = True) -> list[dict]:
    """Run (resuming) Table 3 on the visual mazes `mazes` ("medium", "large") into `out_dir`."""
    known = [m for _, m, _ in TABLE3_COLUMNS]
    for m in methods or ():
        if m not in known:
            raise choice("Table 3 method", m, known)
    columns = [c for c in TABLE3_COLUMNS if methods is None or c[1] in methods]
    return run_table("table3_visual", columns, preset, [f"visual-pointmaze-{m}" for m in mazes], task_ids, seeds,
                     out_dir, checkpoints_root, train_if_missing, progress, run_missing, dict(mazes=mazes))
