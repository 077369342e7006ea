"""Sec. 5.5, inference-time scalability: success and planning time against the test-time budget.

Each planner's budget is its own knob: MCTD's maximum search count, Diffuser's number of DDIM
denoising steps, Diffuser-Random Search's number of samples. Each point also records the NFE
actually spent, so curves of different planners are compared on the NFE axis. Diffusion Forcing
(one pass per replan) is a fixed-budget reference. Planners without a checkpoint are skipped.
"""
from __future__ import annotations

import time
from collections import defaultdict
from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.ticker import NullFormatter

from mctd.checkpoints import split_available
from mctd.errors import choice
from mctd.eval.plots import save_figure
from mctd.eval.provenance import store_names, write_provenance
from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import checkpoint_steps, run_sweep, seed_success
from mctd.eval.tables import row, write_table


# planner label -> (method, budget knob, fixed overrides). MCTD is the paper's (the tree planners'
# default, Table 1's MCTD row); the two arms beyond the paper vary one knob around it.
BUDGETS = {"MCTD": ("mctd", "max_search", {}), "Diffuser": ("diffuser", "sampling_steps", {}),
           "Diffuser-Random Search": ("diffuser_random_search", "samples", {}),
           # beyond the paper: the steeper pyramid of the sparse cpu model (05_ablations, "pyramid slope")
           "MCTD (pyramid slope 5)": ("mctd", "max_search", {"pyramid_slope": 5}),
           # beyond the paper: stochastic DDIM, the largest lever measured (05_ablations, "DDIM eta")
           "MCTD (DDIM eta 1)": ("mctd", "max_search", {"eta": 1.0})}
SEP = " | "  # variant labels are "<planner> | <budget knob>=<value>"


def budget_variants(budgets: dict[str, list[int]]) -> list[tuple[str, str, dict]]:
    """(label, method, overrides) for every planner's budgets ({planner label: [values]}) + DF."""
    out = []
    for label, values in budgets.items():
        if label not in BUDGETS:
            raise choice("scaling planner", label, BUDGETS)
        method, knob, fixed = BUDGETS[label]
        out += [(f"{label}{SEP}{knob}={v}", method, dict(fixed, **{knob: v})) for v in values]
    return out + [("Diffusion Forcing", "diffusion_forcing", {})]


def scaling_section(preset: str, mazes: list[str], budgets: dict[str, list[int]], task_ids: list[int], seeds: list[int],
                    out_dir: Path, checkpoints_root: Path | None = None, train_if_missing: bool = False,
                    progress: bool = True, run_missing: bool = True, base_stores: list[Path] = ()) -> list[dict]:
    """Run (resuming) every budget and write `scaling.csv/.md`, `scaling_<maze>.png` and provenance.

    `run_missing=False` tabulates only the episodes already stored (a partial sweep).
    `base_stores`: stores read through (Table 1's): a budget that is a Table 1 cell (MCTD at 500
    searches, Diffusion Forcing, ...) is those episodes, not run again.

    Rows per (task, planner, budget): success (mean/std over seeds of the task-averaged rate), NFE and
    planning seconds (mean/std over episodes); the `setting` column holds the budget.
    """
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    store = EpisodeStore(out_dir / "episodes.jsonl", base_stores)
    tasks, missing = split_available(preset, mazes, checkpoints_root, train_if_missing)
    rows, all_records = [], []
    for task in tasks:
        maze = task.split("-")[1]
        records = run_sweep(store, preset, [task], [], task_ids, seeds, checkpoints_root=checkpoints_root,
                            train_if_missing=train_if_missing, progress=progress, variants=budget_variants(budgets),
                            run_missing=run_missing)
        all_records += records
        by_label = defaultdict(list)
        for r in records:
            by_label[r["label"]].append(r)
        for label, recs in by_label.items():
            method, _, budget = label.partition(SEP)
            setting = budget or "one pass per replan"
            per_seed = seed_success(recs, task_ids)
            if not per_seed:  # no complete seed yet
                continue
            rows.append(row(task, method, setting, "success", per_seed))
            for metric in ("nfe", "planning_seconds"):
                rows.append(row(task, method, setting, metric, [r[metric] for r in recs]))
        plot_scaling(rows, task, out_dir / f"scaling_{maze}.png")
    write_table(rows, out_dir, "scaling", percent=("success",))
    write_provenance(out_dir / "provenance.json", dict(preset=preset, mazes=mazes, budgets=budgets, task_ids=task_ids,
                     seeds=seeds, run_missing=run_missing,
                     base_stores=store_names(base_stores)),
                     time.perf_counter() - t0, missing_checkpoints=missing,
                     checkpoint_steps=checkpoint_steps(all_records))
    return rows


def plot_scaling(rows: list[dict], task: str, path) -> None:
    """Two panels: success vs mean NFE, planning seconds vs mean NFE (error bars: std over seeds / episodes)."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for method in sorted({r["method"] for r in rows if r["task"] == task}):
        pick = lambda metric: [r for r in rows if r["task"] == task and r["method"] == method and r["metric"] == metric]  # noqa: E731
        nfe, success, secs = pick("nfe"), pick("success"), pick("planning_seconds")
        x = [r["mean"] for r in nfe]
        style = dict(marker="o", capsize=3, label=method, ls="-" if len(x) > 1 else "none")
        axes[0].errorbar(x, [100 * r["mean"] for r in success], [100 * r["std"] for r in success], **style)
        axes[1].errorbar(x, [r["mean"] for r in secs], [r["std"] for r in secs], **style)
    for ax, label in zip(axes, ("success rate (%)", "planning seconds per episode")):
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())  # minor log ticks' labels overlap
        ax.set_xlabel("denoiser evaluations per episode (NFE)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if axes[0].get_legend_handles_labels()[0]:  # an empty panel (nothing stored yet) has no legend
        axes[0].legend(fontsize=8)
    fig.suptitle(task)
    save_figure(fig, path)
