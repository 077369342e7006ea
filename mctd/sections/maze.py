"""Section 5.2 and its appendix tables, point maze: our rows beside the paper's, and the two figures."""
from __future__ import annotations

import time
from pathlib import Path

import torch

from mctd.eval.episodes import run_episode
from mctd.eval.maze_figures import plot_plans_vs_rollouts, plot_tree
from mctd.errors import choice
from mctd.eval.paper_numbers import paper_rows
from mctd.eval.provenance import write_provenance
from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import checkpoint_steps, cost_rows, load_model_and_task, missing_models, run_sweep, success_rows
from mctd.eval.tables import write_table
from mctd.planners.registry import LABELS, build_planner


MAZE_TABLES = {  # table -> the methods (columns) it compares, in the paper's order
    "table1_pointmaze": ["diffuser", "diffuser_replanning", "diffuser_random_search", "diffusion_forcing", "mctd"],
    "goal_inpainting": ["diffuser", "diffuser_replanning", "diffuser_inpainting", "diffuser_inpainting_replanning",
                        "mctd"],
    "stitch": ["diffuser_replanning", "diffusion_forcing", "mctd_replanning"],
}


def maze_table(table: str, preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
               methods: list[str] | None = None, overrides: dict | None = None, checkpoints_root: Path | None = None,
               train_if_missing: bool = False, progress: bool = True, run_missing: bool = True) -> list[dict]:
    """Run (resuming) one point-maze table and write `<table>`, `<table>_cost` + provenance.

    `mazes` name the point-maze tasks ("medium", "large-stitch", ...); `methods` default to the
    table's columns (MAZE_TABLES). Episodes live in one store per output directory, so tables that
    share a method (Diffuser, MCTD) share its episodes. A method without a checkpoint for a maze is
    skipped and named in the provenance. `run_missing=False` tabulates only the episodes already
    stored (a partial sweep); `n` then says how many seeds each cell has.
    """
    if table not in MAZE_TABLES:
        raise choice("maze table", table, MAZE_TABLES)
    methods = methods or MAZE_TABLES[table]
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    store = EpisodeStore(out_dir / "episodes.jsonl")
    tasks = [f"pointmaze-{m}" for m in mazes]
    records = run_sweep(store, preset, tasks, methods, task_ids, seeds, overrides, checkpoints_root,
                        train_if_missing, progress, run_missing=run_missing)
    setting = f"{preset} preset, {len(task_ids)} tasks per seed"
    rows = success_rows(records, setting, task_ids) + paper_rows(table, tasks, [LABELS[m] for m in methods])
    write_table(rows, out_dir, table, percent=("success",))
    write_table(cost_rows(records, setting), out_dir, f"{table}_cost")
    write_provenance(out_dir / f"{table}.provenance.json",
                     dict(table=table, preset=preset, mazes=mazes, methods=methods, task_ids=task_ids, seeds=seeds,
                          overrides=overrides or {}, run_missing=run_missing), time.perf_counter() - t0,
                     episodes=len(records), checkpoint_steps=checkpoint_steps(records),
                     missing_checkpoints=[] if train_if_missing else missing_models(preset, tasks, methods,
                                                                                     checkpoints_root))
    return rows


def figures_section(preset: str, maze: str, out_dir: Path, task_id: int = 1, seed: int = 0,
                    overrides: dict | None = None, checkpoints_root: Path | None = None, threads: int = 1) -> dict:
    """Re-run one seeded episode per method with trajectories kept; draw both figures."""
    torch.set_num_threads(threads)
    out_dir = Path(out_dir)
    model, task = load_model_and_task(preset, f"pointmaze-{maze}", checkpoints_root)
    episodes = {}
    for method in ("diffusion_forcing", "mctd"):
        planner, horizon, params = build_planner(method, model, task, (overrides or {}).get(method))
        episodes[LABELS[method]] = run_episode(task, planner, task_id, seed, horizon, keep_trajectory=True)
        if method == "mctd":
            first = episodes[LABELS[method]]["plans"][0]
            plot_tree(task, first["tree"], first["chosen"], params["guidance_scales"], out_dir / f"tree_{maze}.png",
                      decode=lambda t: model.tokens_to_plan(t)[0].numpy())
    plot_plans_vs_rollouts(task, episodes, out_dir / f"plans_vs_rollouts_{maze}.png")
    return {k: v["success"] for k, v in episodes.items()}
