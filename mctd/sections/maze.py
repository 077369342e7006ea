"""Section 5.2 and its appendix tables, point maze: our rows beside the paper's, and the two figures."""
from __future__ import annotations

from pathlib import Path

import torch

from mctd.eval.episodes import run_episode
from mctd.eval.maze_figures import plot_plans_vs_rollouts, plot_tree
from mctd.errors import choice
from mctd.eval.cells import load_model_and_task
from mctd.eval.tables import cell_text, write_text
from mctd.planners.registry import MCTD_SETTINGS, build_planner, model_preset
from mctd.sections.paper_table import failure_markdown, paper_layout, run_table


# The paper's MCTD as the authors' release runs it is the tree planners' default (its numbers are
# the paper's; `planners.registry`): DDIM eta 0, the search stops at the first *simulation* that
# reaches the goal (Algorithm 1 as printed stops at a fully denoised node: 05_ablations
# "early_stop"), S = 5 subplans, the paper's and the release's tree depth (the sparse cpu
# transformer's 10 tokens make 60 rows: the model's 20 rows per expansion would be depth 3, a tree
# of at most 155 nodes, which 500 searches exhaust).
RELEASE_MCTD = MCTD_SETTINGS["paper"]
# Our configuration ("tuned" rows; each knob that differs from the paper's is in the setting column):
# DDIM eta 1, fresh noise at every step, which removes part of the denoiser's accumulated error.
TUNED_SAMPLER = MCTD_SETTINGS["tuned"]
TUNED_MCTD = dict(RELEASE_MCTD, **TUNED_SAMPLER)
# Fast-MCTD: our sparse model (frame stride 5) + parallel MCTD at the tuned setting, with the
# guidance gradient reused for 10 DDIM steps (experiments/fast_mctd).
FAST_MCTD = MCTD_SETTINGS["fast"]

# table -> its columns (label, method, planner overrides) in the paper's order; extra rows are ours.
MAZE_TABLES = {
    "table1_pointmaze": [
        ("Diffuser", "diffuser", {}), ("Diffuser-Replanning", "diffuser_replanning", {}),
        ("Diffuser-Random Search", "diffuser_random_search", {}),
        ("Diffusion Forcing", "diffusion_forcing", {}),
        ("Diffusion Forcing (tuned)", "diffusion_forcing", TUNED_SAMPLER),
        ("MCTD", "mctd", RELEASE_MCTD), ("MCTD (tuned)", "mctd", TUNED_MCTD),
        ("Fast-MCTD (tuned)", "parallel_mctd", FAST_MCTD)],
    "goal_inpainting": [
        ("Diffuser", "diffuser", {}), ("Diffuser-Replanning", "diffuser_replanning", {}),
        ("Diffuser (goal inpainting)", "diffuser_inpainting", {}),
        ("Diffuser-Replanning (goal inpainting)", "diffuser_inpainting_replanning", {}),
        ("MCTD", "mctd", RELEASE_MCTD)],
    "stitch": [("Diffuser-Replanning", "diffuser_replanning", {}), ("Diffusion Forcing", "diffusion_forcing", {}),
               ("MCTD-Replanning", "mctd_replanning", {})],
}


# The ant rows of Table 1 and of the goal-inpainting table: the point tables' columns on the ant mazes,
# each (task, seed) played by 3 performer trials (Appendix; `mctd.eval.trials`).
ANT_TABLES = {"table1_antmaze": "table1_pointmaze", "goal_inpainting_antmaze": "goal_inpainting"}
MAZE_TABLES.update({ant: MAZE_TABLES[point] for ant, point in ANT_TABLES.items()})
ANT_TRIALS = 3
PAPER_DIFFUSER_DIR = "paper_diffuser"  # <out>/ folder of Table 1's Diffuser columns with the paper's own model


def table_columns(table: str, methods: list[str] | None = None, overrides: dict | None = None) -> list[tuple]:
    """(label, method, planner overrides) of `table`'s columns, only those of `methods` if given;
    `overrides` {method: {parameter: value}} (e.g. a notebook's search budget) go on top of a column's."""
    if table not in MAZE_TABLES:
        raise choice("maze table", table, MAZE_TABLES)
    return [(label, m, dict(o, **(overrides or {}).get(m, {}))) for label, m, o in MAZE_TABLES[table]
            if methods is None or m in methods]


def maze_table(table: str, preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
               methods: list[str] | None = None, overrides: dict | None = None, checkpoints_root: Path | None = None,
               train_if_missing: bool = False, progress: bool = True, run_missing: bool = True) -> list[dict]:
    """Run (resuming) one maze table (`paper_table.run_table`); `mazes` name the point-maze tasks
    ("medium", "large-stitch", ...) or, for ANT_TABLES, the ant mazes; `methods` keep only those
    columns (MAZE_TABLES)."""
    ant = table in ANT_TABLES
    return run_table(table, table_columns(table, methods, overrides), preset,
                     [f"{'antmaze' if ant else 'pointmaze'}-{m}" for m in mazes], task_ids, seeds, out_dir,
                     checkpoints_root, train_if_missing, progress, run_missing, dict(mazes=mazes),
                     trials=ANT_TRIALS if ant else 1)


class MazeTables:
    """Notebook 01's tables from its parsed parameters `p`: each run (resuming) into `out_dir` and
    returned as Markdown in the paper's layout (`paper_layout`: "mean ± std (n seeds)", "—" for no
    cell); `shown` keeps each of its own tables' rows for the claims."""

    def __init__(self, p: dict, out_dir: Path, checkpoints_root: Path | None = None):
        self.p, self.out, self.checkpoints_root, self.shown = p, Path(out_dir), checkpoints_root, {}
        self.overrides = {m: {"max_search": p["max_search"]} for m in ("mctd", "mctd_replanning", "parallel_mctd")} \
            if p.get("max_search") else {}

    def table(self, name: str, preset: str | None = None, methods: list[str] | None = None,
              directory: Path | None = None, mazes: list[str] | None = None) -> str:
        """Run (resuming) and lay out one table, ours beside the paper's (`rows`)."""
        if name not in self.p["tables"]:
            return "skipped (not in `tables`)"
        rows = self.rows(name, preset, methods, directory, mazes)
        return paper_layout(rows) if rows else "no rows (no maze selected)"

    def rows(self, name: str, preset: str | None = None, methods: list[str] | None = None,
             directory: Path | None = None, mazes: list[str] | None = None) -> list[dict]:
        """Run (resuming) one table and return its rows, kept in `shown` unless run into another
        `directory`; `mazes` (default: the notebook's for that table) narrow it."""
        p = self.p
        if mazes is None:
            mazes = p["stitch_mazes"] if name == "stitch" else p.get("ant_mazes", []) if name in ANT_TABLES else p["mazes"]
        rows = maze_table(name, preset or p["preset"], mazes, p["task_ids"], p["seeds"], directory or self.out,
                          methods, overrides=self.overrides, checkpoints_root=self.checkpoints_root,
                          train_if_missing=p["small"], run_missing=p["run_missing"] or p["small"])
        if directory is None:  # the notebook's own tables (another folder's run is not the claims')
            self.shown[name] = rows
        return rows

    @property
    def paper_diffuser_preset(self) -> str:
        """The preset whose Diffuser twin is the paper's own model: `paper` (its twin is diffuser_paper);
        small mode: `small`."""
        return "small" if self.p["small"] else "paper"

    def paper_diffuser(self, mazes: list[str]) -> str:
        """Table 1's Diffuser columns planned by the `paper` preset's Diffuser (diffuser_paper: dense
        plans, 256 DDPM steps) on `mazes`, in `<out>/paper_diffuser/`, laid out beside the main table's
        Diffuser cells (our sparse twin) and the paper's. Small mode runs this code path with the
        `small` preset's twin (the dense model trains for hours)."""
        if "table1_pointmaze" not in self.p["tables"] or not mazes:
            return "skipped (table1_pointmaze not in `tables`, or no maze)"
        preset, directory = self.paper_diffuser_preset, self.out / PAPER_DIFFUSER_DIR
        methods = [m for _, m, _ in MAZE_TABLES["table1_pointmaze"] if m.startswith("diffuser")]
        text = model_comparison(self.rows("table1_pointmaze", preset, methods, directory, mazes),
                                self.shown.get("table1_pointmaze", []),
                                (model_preset("diffuser", preset), model_preset("diffuser", self.p["preset"])))
        write_text(directory / "diffuser_models.md", text)
        return text

    def failure_split(self, name: str) -> str:
        """An ant table's failed episodes, split: did the last plan reach the goal (the performer
        failed) or not (the plan failed)? Markdown (`mctd.eval.trials.failure_split`)."""
        return failure_markdown(self.out, name) if name in self.p["tables"] else "skipped (not in `tables`)"

    def cost(self, name: str):
        """Mean planning seconds, NFE and searches per episode of a table's methods (a DataFrame)."""
        import pandas as pd

        if name not in self.p["tables"]:
            return "skipped"
        return pd.read_csv(self.out / f"{name}_cost.csv").pivot_table(index=["task", "method"], columns="metric",
                                                                       values="mean")


def success_cells(rows: list[dict], source: str = "ours") -> dict[tuple[str, str], dict]:
    """(task, column) -> the success row of `source` ("ours" or "paper")."""
    return {(r["task"], r["method"]): r for r in rows if r["metric"] == "success" and r["source"] == source}


def model_comparison(rows: list[dict], other: list[dict], names: tuple[str, str]) -> str:
    """Markdown: a row per (column, maze) of `rows` (ours or the paper's), our success cell beside
    `other`'s of the same column and maze and the paper's (`names` head the two "ours" columns); "—"
    where one has none."""
    mine, theirs, paper = success_cells(rows), success_cells(other), success_cells(rows, "paper")
    lines = [f"| method | maze | {names[0]} | {names[1]} | paper |", "|---|---|---|---|---|"]
    lines += [f"| {m} | {t.partition('-')[2]} | {cell_text(mine.get((t, m)))} | {cell_text(theirs.get((t, m)))} | "
              f"{cell_text(paper.get((t, m)))} |" for t, m in dict.fromkeys([*mine, *paper])]
    return "\n".join(lines) + "\n"


# Table 1's qualitative claims (Sec. 5.2), checked on our rows: (claim, mazes, kind, columns). "order":
# each column's mean above the next; "no better": the first column's mean exceeds the second's by at
# most the larger of their two seed stds (within seed noise).
TABLE1_CLAIMS = [
    ("MCTD > Diffusion Forcing > Diffuser", ("large", "giant"), "order", ("MCTD", "Diffusion Forcing", "Diffuser")),
    ("Diffuser-Random Search no better than Diffuser", ("medium", "large", "giant"), "no better",
     ("Diffuser-Random Search", "Diffuser")),
    ("Diffuser-Replanning no better than Diffuser", ("medium", "large", "giant"), "no better",
     ("Diffuser-Replanning", "Diffuser")),
]


def check_claims(rows: list[dict], claims=TABLE1_CLAIMS) -> list[dict]:
    """One verdict per (claim, maze) from our success rows: confirmed / not confirmed, with the
    columns' "mean ± std (n)" in %; a maze lacking one of the columns is "no cell"."""
    cells = success_cells(rows)
    out = []
    for claim, mazes, kind, cols in claims:
        for maze in mazes:
            got = [cells.get((f"pointmaze-{maze}", c)) for c in cols]
            values = "; ".join(f"{c} {cell_text(r)}" for c, r in zip(cols, got))
            if not all(got):
                verdict = "no cell"
            elif kind == "order":
                verdict = all(a["mean"] > b["mean"] for a, b in zip(got, got[1:]))
            else:
                verdict = got[0]["mean"] - got[1]["mean"] <= max(got[0]["std"], got[1]["std"])
            if verdict != "no cell":
                verdict = "confirmed" if verdict else "not confirmed"
            out.append(dict(claim=claim, maze=maze, verdict=verdict, values=values))
    return out


def write_claims(verdicts: list[dict], path: Path) -> None:
    """`check_claims`' verdicts as a Markdown table (atomic write)."""
    lines = ["| claim (paper Sec. 5.2) | maze | verdict | ours: success % (seeds) |", "|---|---|---|---|"]
    lines += [f"| {v['claim']} | {v['maze']} | {v['verdict']} | {v['values']} |" for v in verdicts]
    write_text(Path(path), "\n".join(lines) + "\n")


FIGURE_COLUMNS = ("Diffusion Forcing (tuned)", "MCTD (tuned)")  # the Table 1 columns the two figures show


def figures_section(preset: str, maze: str, out_dir: Path, task_id: int = 1, seed: int = 0,
                    overrides: dict | None = None, checkpoints_root: Path | None = None, threads: int = 1) -> dict:
    """Re-run one seeded episode per FIGURE_COLUMNS column with trajectories kept; draw both figures."""
    torch.set_num_threads(threads)
    out_dir = Path(out_dir)
    episodes = {}
    for label, method, params_override in table_columns("table1_pointmaze", overrides=overrides):
        if label not in FIGURE_COLUMNS:
            continue
        model, task = load_model_and_task(model_preset(method, preset, f"pointmaze-{maze}"), f"pointmaze-{maze}",
                                          checkpoints_root)
        planner, horizon, params = build_planner(method, model, task, params_override)
        episodes[label] = run_episode(task, planner, task_id, seed, horizon, keep_trajectory=True)
        if method == "mctd":
            first = episodes[label]["plans"][0]
            plot_tree(task, first["tree"], first["chosen"], params["guidance_scales"], out_dir / f"tree_{maze}.png",
                      decode=lambda t: model.tokens_to_plan(t)[0].cpu().numpy())
    plot_plans_vs_rollouts(task, episodes, out_dir / f"plans_vs_rollouts_{maze}.png")
    return {k: v["success"] for k, v in episodes.items()}
