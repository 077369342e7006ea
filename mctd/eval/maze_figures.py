"""Point-maze figures of the paper: plans vs rollouts (Fig. "pointmaze samples") and the search
tree (Fig. "tree sample": each node's partially denoised plan and its jumpy-denoised simulation,
edges labelled by guidance level, the chosen path highlighted)."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from mctd.eval.plots import draw_maze, save_figure


def plot_plans_vs_rollouts(task, episodes: dict, path) -> None:
    """episodes: {method label: record with 'plans', 'rollout', 'goal', 'success'} -> one panel each."""
    fig, axes = plt.subplots(1, len(episodes), figsize=(4.2 * len(episodes), 4.4), squeeze=False)
    for ax, (label, rec) in zip(axes[0], episodes.items()):
        draw_maze(ax, task.geometry)
        first = rec["plans"][0]
        plan = np.concatenate([first["start"][None], first["plan"]])
        ax.plot(plan[:, 0], plan[:, 1], "--", color="tab:blue", lw=1.3, label="first plan")
        ax.plot(rec["rollout"][:, 0], rec["rollout"][:, 1], "-", color="tab:orange", lw=1.6, label="rollout")
        ax.plot(*rec["rollout"][0], "o", color="black", ms=5)
        ax.plot(*rec["goal"][:2], "*", color="gold", ms=13, mec="black")
        ax.set_title(f"{label}: {'success' if rec['success'] else 'failure'}")
    axes[0][0].legend(loc="lower right", fontsize=8)
    save_figure(fig, path)


def plot_tree(task, tree, chosen, guidance_scales, path, decode) -> None:
    """The search along its chosen path, one row per depth: the path's node at that depth and its
    siblings (one per meta-action tried), each a small maze with its partially denoised plan (grey;
    the x_t tokens decoded as if clean by `decode`) and its jumpy simulation (blue); the chosen path
    is outlined in red. Without a chosen node the path follows the most visited child."""
    if chosen is None:
        chosen = tree
        while chosen.children:
            chosen = max(chosen.children.values(), key=lambda n: n.visits)
    steps = chosen.path()[1:]
    cols = max(len(n.parent.children) for n in steps) if steps else 1
    fig, axes = plt.subplots(max(1, len(steps)), cols, figsize=(2.4 * cols, 2.9 * max(1, len(steps)) + 0.6),
                             squeeze=False)
    for row, node in zip(axes, steps):
        siblings = sorted(node.parent.children.values(), key=lambda n: n.action)
        for ax, n in zip(row, siblings):
            draw_maze(ax, task.geometry)
            if n.tokens is not None:
                noisy = decode(n.tokens)
                ax.plot(noisy[:, 0], noisy[:, 1], ".", color="0.35", ms=2)
            if n.simulated is not None:
                ax.plot(n.simulated[:, 0], n.simulated[:, 1], "-", color="tab:blue", lw=1.3)
            ax.set_title(f"depth {n.depth}, g={guidance_scales[n.action]:g}\nr={n.reward:.2f}, visits {n.visits}",
                         fontsize=9, color="red" if n is node else "black")
            if n is node:
                for spine in ax.spines.values():
                    spine.set_edgecolor("red")
                    spine.set_linewidth(2.5)
        for ax in row[len(siblings):]:
            ax.axis("off")
    fig.suptitle(f"MCTD search tree ({len(tree.nodes()) - 1} nodes) along the chosen path (red), one row per depth,\n"
                 "each with its siblings; g: guidance scale (meta-action), r: simulation reward; "
                 "grey: partially denoised plan, blue: its jumpy simulation", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
