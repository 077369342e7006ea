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


def plot_tree(task, tree, chosen, guidance_scales, path, decode, max_nodes: int = 24) -> None:
    """Tree layout by depth; each node is a small maze showing its noisy plan (grey; the x_t tokens
    decoded as if clean by `decode`, tokens -> frames) and its simulated plan (colour); the chosen
    path is outlined in red."""
    nodes = [n for n in tree.nodes() if n.depth > 0][:max_nodes]
    on_path = set(map(id, chosen.path())) if chosen is not None else set()
    depths = sorted({n.depth for n in nodes})
    per_depth = {d: [n for n in nodes if n.depth == d] for d in depths}
    cols = max(len(v) for v in per_depth.values())
    number = {id(n): k for k, n in enumerate(nodes, start=1)}  # node numbers shown in the titles
    fig = plt.figure(figsize=(1.9 * cols, 2.3 * len(depths) + 0.4))
    for r, d in enumerate(depths):
        for c, n in enumerate(per_depth[d]):
            ax = fig.add_subplot(len(depths), cols, r * cols + c + 1)
            draw_maze(ax, task.geometry)
            if n.tokens is not None:
                noisy = decode(n.tokens)
                ax.plot(noisy[:, 0], noisy[:, 1], ".", color="0.35", ms=1.5)
            if n.simulated is not None:
                ax.plot(n.simulated[:, 0], n.simulated[:, 1], "-", color="tab:blue", lw=1)
            scale = guidance_scales[n.action]
            parent = f"#{number[id(n.parent)]}" if id(n.parent) in number else "root"
            ax.set_title(f"#{number[id(n)]} <- {parent} g={scale:g}\nr={n.reward:.2f} visits={n.visits}", fontsize=7,
                         color="red" if id(n) in on_path else "black")
            if id(n) in on_path:
                for s in ax.spines.values():
                    s.set_edgecolor("red")
                    s.set_linewidth(2)
    fig.suptitle("MCTD search tree: rows are depths, '#k <- #p g=s' is node k expanded from p with guidance s; "
                 "grey: partially denoised plan, blue: its jumpy simulation; red: chosen path", fontsize=8)
    save_figure(fig, path)
