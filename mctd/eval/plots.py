"""Figures: mazes with plans drawn on them."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mctd.io import atomic_path, commit  # noqa: E402


def draw_maze(ax, geometry) -> None:
    """Walls as grey blocks in world coordinates."""
    rows, cols = geometry.maze_map.shape
    half = geometry.unit / 2
    for i, j in np.argwhere(geometry.maze_map == 1):
        x, y = geometry.ij_to_xy((i, j))
        ax.add_patch(plt.Rectangle((x - half, y - half), geometry.unit, geometry.unit, color="0.55", lw=0))
    lo = geometry.ij_to_xy((0, 0)) - half
    hi = geometry.ij_to_xy((rows - 1, cols - 1)) + half
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def save_figure(fig, path) -> None:
    path = Path(path)
    tmp = atomic_path(path)
    try:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format=path.suffix.lstrip(".") or "png")
        commit(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
        plt.close(fig)


def plot_samples(task, plans: dict, path, title: str = "", per_panel: int = 5) -> None:
    """Two panels: unguided and goal-guided samples (green valid, red invalid), starts and goals."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 4.6))
    for ax, kind, ok in ((axes[0], "unguided", "valid"), (axes[1], "guided", "guided_reach")):
        draw_maze(ax, task.geometry)
        for k in range(min(per_panel, len(plans[kind]))):
            p = np.concatenate([plans["start"][k][None], plans[kind][k]])
            ax.plot(p[:, 0], p[:, 1], "-", color="tab:green" if plans[ok][k] else "tab:red", lw=1.2, alpha=0.8)
            ax.plot(*plans["start"][k], "o", color="black", ms=4)
            if kind == "guided":
                ax.plot(*plans["goal"][k], "*", color="gold", ms=11, mec="black")
        ax.set_title(f"{kind}: {np.mean(plans[ok]):.0%} {'valid' if kind == 'unguided' else 'valid + reach goal'}")
    fig.suptitle(title)
    save_figure(fig, path)
