"""Section 5.3, robot-arm cube manipulation: Table 2 beside the paper's, the performer alone, and
the figure of a holistic plan against an object-wise one."""
from __future__ import annotations

from pathlib import Path

import torch

from mctd.errors import choice
from mctd.eval.cube_figures import plot_cube_plans
from mctd.eval.cells import load_model_and_task
from mctd.eval.tables import binomial_row, copy_committed, read_table, write_table
from mctd.io import write_json
from mctd.performer.evaluation import subgoal_trials
from mctd.performer.training import get_performer
from mctd.planners.registry import build_planner, model_preset
from mctd.sections.maze import RELEASE_MCTD
from mctd.sections.paper_table import run_table
from mctd.tasks import cube_data
from mctd.performer.cube_task import performer_recipe

CUBE_COUNTS = tuple(cube_data.CUBES)
# Table 2's columns in the paper's order. MCTD and MCTD-Replanning: object-wise guidance (meta-action
# = cube x scale from {1, 2, 4}) and the release's search (stop at the first goal-reaching
# simulation, S = 5 subplans); the single-cube-performer column is the paper's parenthetical one.
# MCTD-Replanning's plans move one cube each (`hold_others`, the authors' code; replanning strings the
# moves together, Sec. 5.3) onto a free target, or to a temporary place when cubes sit on each
# other's targets (`legal_moves`, after the authors' code). MCTD's one plan must move every cube in
# turn, so it holds none (the paper's "holistic plan entanglements"; held, it scores 4 % on double:
# experiments/cubes/README.md). The last column is ours, not the paper's: MCTD-Replanning whose plan
# evaluator also zeroes plans that slide a resting cube across (`Cubes.slide_step`), which the
# performer, trained on play data that lifts every cube it moves, cannot follow (traced on single).
CUBE_MCTD = dict(RELEASE_MCTD)
SLIDE_STEP = 0.3   # units a resting cube may shift across in one frame (a resting cube jitters ~0.03)
CUBE_TABLES = {
    "table2_cubes": [
        ("Diffuser", "diffuser", {}), ("Diffuser-Replanning", "diffuser_replanning", {}),
        ("Diffusion Forcing", "diffusion_forcing", {}),
        ("MCTD", "mctd", dict(CUBE_MCTD, hold_others=False, legal_moves=False)),
        ("MCTD-Replanning", "mctd_replanning", CUBE_MCTD),
        ("MCTD-Replanning (single-cube performer)", "mctd_replanning", dict(CUBE_MCTD, performer="single")),
        ("MCTD-Replanning (slide rule, ours)", "mctd_replanning", dict(CUBE_MCTD, slide_step=SLIDE_STEP))],
}


def cube_table(preset: str, cubes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
               methods: list[str] | None = None, overrides: dict | None = None, checkpoints_root: Path | None = None,
               train_if_missing: bool = False, progress: bool = True, run_missing: bool = True,
               table: str = "table2_cubes") -> list[dict]:
    """Run (resuming) Table 2 on `cubes` (cube counts) and write it beside the paper's.

    methods: keep only those columns; overrides {method: {...}}: on top of every column of that method.
    """
    for c in cubes:
        if c not in CUBE_COUNTS:
            raise choice("cube count", c, CUBE_COUNTS)
    columns = [(label, m, dict(o, **(overrides or {}).get(m, {}))) for label, m, o in CUBE_TABLES[table]
               if methods is None or m in methods]
    return run_table(table, columns, preset, [f"cube-{c}" for c in cubes], task_ids, seeds, out_dir,
                     checkpoints_root, train_if_missing, progress, run_missing, dict(cubes=cubes))


PERFORMER_FILES = ("performer_alone.csv", "performer_alone.md", "performer_alone.json")


def performer_section(preset: str, cubes: list[str], out_dir: Path, aheads=(10, 50), trials: int = 50,
                      checkpoints_root: Path | None = None, train_if_missing: bool = False,
                      dataset_root: Path | None = None, threads: int = 1, measure: bool = True,
                      committed: Path | None = None) -> list[dict]:
    """The performer alone: success at reaching subgoals `ahead` env steps along held-out play
    trajectories (`performer.evaluation.subgoal_trials`), per cube count, written as a table.

    `measure=False` takes the table as measured and committed in the folder `committed` instead
    (copied into `out_dir`): measuring regenerates each cube count's validation play data (~67 MB,
    ~8 minutes here) and runs the trials, which a default notebook run does not."""
    if not measure:
        out_dir = Path(out_dir)
        copy_committed(committed, out_dir, PERFORMER_FILES)
        return [r for r in read_table(out_dir / "performer_alone.csv") if r["task"] in {f"cube-{c}" for c in cubes}]
    torch.set_num_threads(threads)
    recipe = performer_recipe(preset)
    rows, details = [], []
    for c in cubes:
        policy, config = get_performer(recipe, c, checkpoints_root, train_if_missing, dataset_root)
        trained = config["data"]   # its training recipe; the held-out split is that recipe's val split
        val = cube_data.recipe(c, episodes=trained["episodes"], episode_length=trained["episode_length"],
                               seed=trained["seed"], split="val")
        data = cube_data.load_or_generate(val, dataset_root, progress=False)
        for ahead in aheads:
            r = subgoal_trials(policy, c, data, ahead, trials=trials)
            details.append(dict(r, performer=f"{recipe}/cube-{c}", performer_step=config["step"]))
            rows.append(binomial_row(f"cube-{c}", f"performer, subgoal {ahead} steps ahead",
                                     f"{recipe} performer step {config['step']}, {trials} trials, "
                                     f"{r['budget']}x{ahead} steps, radius {r['radius']}", r["success"], trials))
    out_dir = Path(out_dir)
    write_table(rows, out_dir, "performer_alone", percent=("success",))
    write_json(out_dir / "performer_alone.json", details)
    return rows


# The paper's Fig. "cube plans" (b) and (c): a holistic plan against an object-wise one of MCTD-Replanning.
FIGURE_COLUMNS = (("Holistic plan (Diffusion Forcing)", "diffusion_forcing", {}),
                  ("Object-wise plan (MCTD-Replanning)", "mctd_replanning", CUBE_MCTD))


def plan_figure(preset: str, out_dir: Path, cubes: str = "double", task_id: int = 1, seed: int = 0,
                overrides: dict | None = None, checkpoints_root: Path | None = None,
                train_if_missing: bool = False) -> Path:
    """Fig. "cube plans": the first plan of a holistic planner against an object-wise one on one task."""
    task_name = f"cube-{cubes}"
    panels = []
    for title, method, extra in FIGURE_COLUMNS:
        model, task = load_model_and_task(model_preset(method, preset, task_name), task_name, checkpoints_root,
                                          train_if_missing)
        planner, _, _ = build_planner(method, model, task, dict(extra, **(overrides or {}).get(method, {})))
        env = task.make_env()
        obs, goal = task.reset(env, task_id, seed)
        env.close()
        result = planner.plan(task, obs, goal, torch.Generator().manual_seed(seed))
        panels.append((title, task.planned_state(obs), result.plan, goal, result.value))
    out = Path(out_dir) / f"plans_{cubes}_task{task_id}.png"
    plot_cube_plans(task, panels, out)
    return out
