"""Sec. 5.6 ablations as data: each table is a list of (column label, method, planner overrides).

`run_ablation(name, ...)` runs one table through the resumable sweep and writes it (tidy CSV +
Markdown + provenance). Column labels follow the paper's tables.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

from mctd.checkpoints import get_checkpoint, split_available
from mctd.diffusion.checkpoint import read_config
from mctd.diffusion.sampling import scheduling_matrix
from mctd.errors import choice
from mctd.eval.paper_numbers import paper_rows
from mctd.eval.provenance import store_names, write_provenance
from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import checkpoint_steps, cost_rows, run_sweep, success_rows
from mctd.eval.tables import write_table
from mctd.planners.registry import MCTD_SETTINGS

# paper Sec. 5.6.2: exploration-biased (1) .. exploitation-biased (4), extremes (5); floats, as the
# planners' defaults are, so Set 2 (the point maze's default) keys Table 1's episodes
META_ACTION_SETS = {
    "Set 1": [0.0, 0.02, 0.05, 0.07, 0.1], "Set 2": [0.0, 0.1, 0.5, 1.0, 2.0], "Set 3": [0.5, 1.0, 2.0, 3.0, 4.0],
    "Set 4": [4.0, 5.0, 6.0, 7.0, 8.0], "Set 5": [0.1, 0.1, 1.0, 10.0, 100.0],
}
ONE_SHOT = 10_000  # a jumpy interval past the last row: simulation jumps straight to a clean plan


def subplan_steps(subplans: int, last_row: int) -> int:
    """partial_denoising_steps giving `subplans` expansions from noise to clean (S, Sec. 5.6.3)."""
    return max(1, math.ceil(last_row / subplans))


def ablation_variants(name: str, last_row: int) -> list[tuple[str, str, dict]]:
    """The columns of ablation table `name`; `last_row` is the pyramid matrix's last row."""
    tables = {
        # At MCTD's eta 0; beyond the paper, 5 children at eta 1 (set against ddim_eta's MCTD eta=1).
        "greedy_search": [(f"{k} children", "greedy", {"children": k}) for k in (5, 10, 15, 20)]
                         + [("5 children, eta=1", "greedy", {"children": 5, "eta": 1.0})],
        "meta_action_sets": [(label, "mctd", {"guidance_scales": s}) for label, s in META_ACTION_SETS.items()],
        "subplan_count": [(f"S={s}", "mctd", {"partial_denoising_steps": subplan_steps(s, last_row)})
                          for s in (1, 3, 5, 20)],
        "causal_denoising": [("DFwoCD", "diffusion_forcing", {"schedule": "full_sequence"}),
                             ("DF", "diffusion_forcing", {}),
                             ("MCTDwoCD", "mctd", {"schedule": "full_sequence"}), ("MCTD", "mctd", {})],
        "uct_weight": [(f"W={w:g}", "mctd", {"uct_weight": w}) for w in (0.0, math.sqrt(2), 3.0, 5.0, 10.0)],
        "jumpiness": [(f"C={c}", "mctd", {"jumpy_interval": c}) for c in (1, 5, 10, 20, 50)]
                     + [("one-shot", "mctd", {"jumpy_interval": ONE_SHOT})],
        # Beyond the paper: stop at the first goal-reaching simulated plan of any node (the release;
        # the base), at the first goal-reaching fully denoised plan (Algorithm 1 as printed), or
        # search the whole budget and return the best-valued plan.
        "early_stop": [("early stop on simulation", "mctd", {}),
                       ("early stop on a denoised plan", "mctd", {"stop_on": "terminal"}),
                       ("no early stop", "mctd", {"early_stop": False})],
        # Beyond the paper: the pyramid's level gap between adjacent tokens. The release's slope 1
        # on 10-env-step tokens is slope 5 on the cpu preset's 50-env-step tokens (frame stride 5).
        "pyramid_slope": [(f"{label} s={k}", m, {"pyramid_slope": k} if k != 1 else {})
                          for label, m in (("DF", "diffusion_forcing"), ("MCTD", "mctd")) for k in (1, 5)],
        # Beyond the paper: DDIM eta (release 0) with both early-stop rules; eta 1 draws fresh
        # noise at every step, which removes part of a denoiser's accumulated error (00_denoiser).
        "ddim_eta": [(f"{label}, eta={eta:g}", "mctd", dict(stop, **({"eta": eta} if eta else {})))
                     for label, stop in (("early stop on simulation", {}),
                                         ("early stop on a denoised plan", {"stop_on": "terminal"}))
                     for eta in (0.0, 1.0)],
    }
    if name not in tables:
        raise choice("ablation", name, tables)
    return tables[name]


ABLATIONS = ("greedy_search", "meta_action_sets", "subplan_count", "causal_denoising", "uct_weight", "jumpiness",
             "early_stop", "pyramid_slope", "ddim_eta")


def check_ablations(names: list[str]) -> None:
    for name in names:
        if name not in ABLATIONS:
            raise choice("ablation", name, ABLATIONS)


# Every MCTD column varies one knob around Table 1's MCTD (the tree planners' default, the paper's
# configuration as the release runs it): its base cell is Table 1's episodes (`run_ablation`'s
# `base_stores`).
ABLATION_BASE = MCTD_SETTINGS["paper"]
WITH_COST = ("subplan_count", "uct_weight", "jumpiness", "early_stop", "pyramid_slope", "ddim_eta")  # the paper reports run time and search count


def pyramid_last_row(preset: str, task: str, checkpoints_root=None, train_if_missing=False) -> int:
    """Last row of the pyramid matrix (at the checkpoint's own slope) that plans `task`."""
    cfg = read_config(get_checkpoint(preset, task, checkpoints_root, train_if_missing))
    tokens = cfg["data"]["horizon"] // cfg["data"]["frame_stride"] // cfg["data"]["frame_stack"]
    sched = cfg["schedule"]
    return scheduling_matrix("pyramid", tokens, sched["sampling_steps"], sched.get("pyramid_slope", 1)).shape[0] - 1


def run_ablation(name: str, preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
                 max_search: int = 500, checkpoints_root: Path | None = None,
                 train_if_missing: bool = False, progress: bool = True, run_missing: bool = True,
                 base_stores: list[Path] = ()) -> list[dict]:
    """Run ablation table `name` on `mazes` (resuming) and write it; return the tidy rows.

    `run_missing=False` tabulates only the episodes already stored (a partial sweep).
    `base_stores`: other sections' episode stores read through (Table 1's): an episode with the
    same key there is used, not run again (the base cells).
    The subplan count S is translated per maze (different mazes may have different plan lengths).
    """
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    tasks, missing = split_available(preset, mazes, checkpoints_root, train_if_missing)
    records = []
    store = EpisodeStore(out_dir / "episodes.jsonl", base_stores)
    for task in tasks:
        last_row = pyramid_last_row(preset, task, checkpoints_root, train_if_missing)
        variants = [(label, m, dict(ABLATION_BASE, **o, max_search=max_search) if m.startswith("mctd") else o)
                    for label, m, o in ablation_variants(name, last_row)]
        records += run_sweep(store, preset, [task], [], task_ids, seeds, checkpoints_root=checkpoints_root,
                             train_if_missing=train_if_missing, progress=progress, variants=variants,
                             run_missing=run_missing)
    setting = f"{preset} preset, {len(task_ids)} tasks per seed"
    rows = success_rows(records, setting, task_ids)
    if name in WITH_COST:
        rows += [r for r in cost_rows(records, setting) if r["metric"] in ("planning_seconds", "searches")]
    rows += paper_rows(name, tasks)
    write_table(rows, out_dir, name, percent=("success",))
    write_provenance(out_dir / f"{name}.provenance.json",
                     dict(ablation=name, preset=preset, mazes=mazes, task_ids=task_ids, seeds=seeds,
                          max_search=max_search, run_missing=run_missing,
                          base_stores=store_names(base_stores)), time.perf_counter() - t0,
                     episodes=len(records), checkpoint_steps=checkpoint_steps(records),
                     missing_checkpoints=missing)
    return rows


def ablation_frame(rows: list[dict]):
    """A table's rows as a DataFrame: one row per (task, metric), one column per (source, method),
    cells "mean ± std" (success in %), "—" where a table has no such cell."""
    import pandas as pd

    t = pd.DataFrame(rows)
    t["cell"] = [f"{100 * m:.0f} ± {100 * s:.0f}" if k == "success" else f"{m:.3g} ± {s:.2g}"
                 for m, s, k in zip(t["mean"], t["std"], t["metric"])]
    return t.pivot_table(index=["task", "metric"], columns=["source", "method"], values="cell",
                         aggfunc="first").fillna("—")


class AblationTables:
    """Notebook 05's tables from its parsed parameters `p`, run (resuming) into `out_dir`; the base
    cells read from `base_stores` (Table 1's episodes); the subplan table on `p["subplan_mazes"]`."""

    def __init__(self, p: dict, out_dir: Path, checkpoints_root: Path | None = None, base_stores: list[Path] = ()):
        self.p, self.out, self.checkpoints_root, self.base_stores = p, Path(out_dir), checkpoints_root, base_stores

    def table(self, name: str):
        p = self.p
        if name not in p["ablations"]:
            return "skipped (not in `ablations`)"
        mazes = p["subplan_mazes"] if name == "subplan_count" else p["mazes"]
        return ablation_frame(run_ablation(name, p["preset"], mazes, p["task_ids"], p["seeds"], self.out,
                                           p["max_search"], self.checkpoints_root, train_if_missing=p["small"],
                                           run_missing=p["run_missing"] or p["small"], base_stores=self.base_stores))
