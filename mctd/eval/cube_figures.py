"""Cube figures (paper Fig. "cube plans"): planned cube paths seen from above, one panel per plan."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from mctd.eval.plots import save_figure


def plot_cube_plans(task, panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, float]], path) -> None:
    """panels [(title, start (3n,), plan (T, 3n), goal (3n,), value)]: each cube's planned x-y path
    from its start (circle) to its end (square), its goal as a cross, one colour per cube."""
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4.2), squeeze=False, sharex=True, sharey=True)
    for ax, (title, start, plan, goal, value) in zip(axes[0], panels):
        frames = task.positions(np.concatenate([np.asarray(start)[None], plan]))
        goals = task.positions(goal)
        for i in range(task.n):
            line, = ax.plot(frames[:, i, 0], frames[:, i, 1], "-", lw=1.5, label=f"cube {i}")
            ax.plot(*frames[0, i, :2], "o", color=line.get_color())
            ax.plot(*frames[-1, i, :2], "s", color=line.get_color())
            ax.plot(*goals[i, :2], "x", color=line.get_color(), ms=10, mew=2)
        ax.set_title(f"{title}\nplan value {value:.2f}", fontsize=9)
        ax.set_xlabel("x (10 cm)")
        ax.set_aspect("equal", adjustable="box")
    axes[0][0].set_ylabel("y (10 cm)")
    axes[0][0].legend(fontsize=8)
    save_figure(fig, path)
