"""Cube figures (paper Fig. "cube plans"): planned cube paths seen from above, one panel per plan."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from mctd.eval.plots import save_figure


def plot_cube_plans(task, panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, float]], path) -> None:
    """panels [(title, start (3n,), plan (T, 3n), goal (3n,), value)]: each cube's planned x-y path
    from its start (circle) to its end (square), its goal as a cross, one colour per cube; every
    panel shows the same square region around all of them."""
    drawn = [(title, task.positions(np.concatenate([np.asarray(start)[None], plan])), task.positions(goal), value)
             for title, start, plan, goal, value in panels]
    xy = np.concatenate([np.concatenate([f[:, :, :2].reshape(-1, 2), g[:, :2]]) for _, f, g, _ in drawn])
    centre, half = (xy.max(0) + xy.min(0)) / 2, (xy.max(0) - xy.min(0)).max() / 2 + 0.1
    fig, axes = plt.subplots(1, len(drawn), figsize=(4.4 * len(drawn), 5.0), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (title, frames, goals, value) in zip(axes[0], drawn):
        for i in range(task.n):
            c = colours[i % len(colours)]
            ax.plot(frames[:, i, 0], frames[:, i, 1], "-", lw=1.5, color=c)
            ax.plot(*frames[0, i, :2], "o", color=c, ms=7)
            ax.plot(*frames[-1, i, :2], "s", color=c, ms=7)
            ax.plot(*goals[i, :2], "x", color=c, ms=11, mew=2.5)
        ax.set_title(f"{title}\nplan value {value:.2f}", fontsize=10)
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_aspect("equal")
        ax.set_xlabel("x (10 cm)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("y (10 cm)")
    handles = [Line2D([], [], color=colours[i % len(colours)], lw=1.5, label=f"cube {i}") for i in range(task.n)]
    handles += [Line2D([], [], color="0.3", ls="", marker=m, ms=8, mew=2, label=label)
                for m, label in (("o", "start"), ("s", "plan's end"), ("x", "goal"))]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    save_figure(fig, path)
