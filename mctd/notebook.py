"""What every notebook's first cells use: parameters, where outputs go, and what is still missing.

A notebook by default rebuilds its tables from the committed episode stores in minutes: it writes
into `runs/<notebook>/` (git ignores it), whose store is first seeded with the committed records of
`figures/<notebook>/`, runs no missing episode, and ends by naming what is missing and the command
that runs it. `run_missing=true` runs the missing episodes; `publish=true` writes the tracked
`figures/<notebook>/` instead; `small=true` is the same code path with tiny numbers (CI), into
`runs/small/<notebook>/`.

papermill `-p` passes strings ("true", "[1, 2]"); `parameters(...)` parses each value to the type of
its default, checks it against its name's domain (`DOMAINS`: known names, ranges) and rejects
unknown names, including a misspelt `-p` that papermill injects as a new variable, before any work
starts.
"""
from __future__ import annotations

import ast
from pathlib import Path

from mctd import devices
from mctd.config import parse_value, preset_names
from mctd.errors import ConfigError, choice
from mctd.eval.compare import COMMITTED_MARK
from mctd.eval.executor import EXECUTORS, use as use_executor
from mctd.eval.provenance import set_command
from mctd.eval.store import EpisodeStore, missing_episodes
from mctd.eval.sweep import MAX_SEED, TASK_IDS
from mctd.sections.ablations import ABLATIONS
from mctd.sections.maze import MAZE_TABLES
from mctd.tasks.antmaze_data import ANT_MAZES
from mctd.tasks.cube_data import CUBES
from mctd.tasks.pointmaze import MAZES
from mctd.visual.models import VISUAL_MAZES

REPO = Path(__file__).resolve().parent.parent
FIGURES = REPO / "figures"                # what notebooks publish (tracked)
RUNS = REPO / "runs"                      # default output of every notebook run (ignored by git)
SMALL_OUT = RUNS / "small"                # small mode never writes into the tracked figures/
STORE = "episodes.jsonl"                  # each notebook's episode store, in its output folder


def _names(valid, kind: str, allow: tuple = ()):
    """A domain: every value one of `valid` (or of `allow`)."""
    def check(name, values):
        for v in values:
            if v not in valid and v not in allow:
                raise choice(f"{kind} in {name}:", v, valid)
    return check


def _numbers(low: float, high: float | None = None, kind: str = "a whole number"):
    """A domain: every value in [low, high] (None: no upper bound)."""
    def check(name, values):
        for v in values:
            if v < low or (high is not None and v > high):
                bound = f"at least {low}" if high is None else f"in {low}..{high}"
                raise ConfigError(f"{name} must be {kind} {bound}, got {v!r}")
    return check


_presets = _names(preset_names(), "preset")
_point_mazes = _names(tuple(MAZES), "point maze")
_positive = _numbers(1, kind="a count")
_seeds = _numbers(0, MAX_SEED)
_non_negative = _numbers(0, kind="a number")
# Every notebook parameter's domain beyond its type, by name (one place for all notebooks).
DOMAINS = {
    "preset": _presets, "presets": _presets, "other_presets": _presets, "bench_presets": _presets,
    "diffuser_presets": _presets,
    "mazes": _point_mazes, "paper_diffuser_mazes": _point_mazes, "visual_mazes": _names(VISUAL_MAZES, "visual maze"), "bench_mazes": _point_mazes, "subplan_mazes": _point_mazes,
    "stitch_mazes": _names(tuple(f"{m}-stitch" for m in ("medium", "large")), "stitch maze"),
    "ant_mazes": _names(tuple(ANT_MAZES), "ant maze"),
    "cubes": _names(tuple(CUBES), "cube count"), "tables": _names(tuple(MAZE_TABLES), "maze table"),
    "ablations": _names(ABLATIONS, "ablation"),
    "task_ids": _numbers(min(TASK_IDS), max(TASK_IDS)), "seeds": _seeds, "bench_seeds": _seeds, "gate_seeds": _seeds,
    "max_search": _positive, "max_searches": _positive, "slope_max_searches": _positive,
    "eta1_max_searches": _positive, "diffuser_steps": _positive, "random_search_samples": _positive,
    "samples": _positive, "performer_trials": _positive, "frame_probes": _positive, "replay_segments": _positive, "pyramid_slopes": _positive,
    "guidance_scale": _non_negative, "diffuser_guidance_scale": _non_negative, "gate_eta": _non_negative,
    "device": lambda name, values: [devices.check_device(v) for v in values],
    "executor": _names(EXECUTORS, "executor"), "workers": _positive,
}


def check_domains(values: dict) -> None:
    """ConfigError for the first value outside its name's domain (`DOMAINS`; None passes)."""
    for name, value in values.items():
        if name in DOMAINS and value is not None:
            DOMAINS[name](name, value if isinstance(value, list) else [value])


def injected_names(history: list[str] | None = None) -> list[str]:
    """Names papermill assigned in its injected cell ("# Parameters" then `name = value` lines), read
    from the kernel's input history (IPython's `In`); [] outside a kernel or when nothing was injected."""
    if history is None:
        try:
            history = get_ipython().user_ns.get("In", [])  # noqa: F821 (defined inside IPython)
        except NameError:
            return []
    names = []
    for source in history:
        if source.splitlines()[:1] == ["# Parameters"]:
            try:
                tree = ast.parse(source)
            except SyntaxError:
                continue
            names += [t.id for node in tree.body if isinstance(node, ast.Assign) for t in node.targets
                      if isinstance(t, ast.Name)]
    return names


def parameters(given: dict, types: dict, notebook: str | None = None, injected: list[str] | None = None) -> dict:
    """Parse notebook parameters `given` ({name: value}) against `types` ({name: type}).

    Every name papermill injected (`injected`, default `injected_names()`) must be one of `types`;
    with `notebook` the provenance of what this run writes records the notebook and its parameters.
    A `device` becomes this process's (`mctd.devices.use`): every model the notebook loads or trains
    goes there; `executor` (with `workers`, `ray_address`) becomes the one its sweeps play their
    missing episodes with (`mctd.eval.executor.use`).
    """
    for name in list(given) + (injected_names() if injected is None else injected):
        if name not in types:
            raise choice("notebook parameter", name, types)
    out = {name: parse_value(name, value, types[name]) for name, value in given.items()}
    check_domains(out)
    if out.get("device"):
        devices.use(out["device"])
    if out.get("executor"):
        use_executor(out["executor"], out.get("ray_address"), out.get("workers"))
    if notebook:
        set_command(f"notebooks/{notebook}.ipynb " + " ".join(f"-p {k} {v!r}" for k, v in out.items()))
    return out


def output_dir(notebook: str, small: bool, out_dir: str | None = None, publish: bool = False) -> Path:
    """Where a run writes: `out_dir` if given, else runs/small/<nb>/ (small), figures/<nb>/ (publish)
    or runs/<nb>/, whose stores (*.jsonl) are seeded with the committed figures/<nb>/ records."""
    if small and publish:
        raise ConfigError("publish=true writes the tracked figures/ and small=true is a test run: choose one")
    if out_dir:
        path = Path(out_dir)
        return path if path.is_absolute() else REPO / path
    if small:
        return SMALL_OUT / notebook
    if publish:
        return FIGURES / notebook
    path = RUNS / notebook
    for store in sorted((FIGURES / notebook).glob("*.jsonl")):  # episodes and what is derived from them
        seed_store(store, path / store.name)
    return path


def shown_as_committed(notebook: str, out: Path, table: str) -> str:
    """The committed figures/<notebook>/<table>.md, for a run that does not measure it; a mark in
    `out` tells `make figures`'s comparison so (`mctd.eval.compare.COMMITTED_MARK`)."""
    out = Path(out)
    if out.resolve() != (FIGURES / notebook).resolve():
        out.mkdir(parents=True, exist_ok=True)
        (out / f"{table}{COMMITTED_MARK}").write_text(f"figures/{notebook}/{table}.md shown as committed\n")
    return (FIGURES / notebook / f"{table}.md").read_text()


def section_stores(notebook: str, out: Path) -> list[Path]:
    """Another notebook's episode stores, to read through: its run beside `out` (same folder tree)
    and its committed figures/<notebook>/ (05's base cells are 01's Table 1 episodes)."""
    return [Path(out).parent / notebook / STORE, FIGURES / notebook / STORE]


def seed_store(source: Path, target: Path) -> int:
    """Append to the store `target` every record of `source` it lacks; returns how many."""
    if not Path(source).exists():
        return 0
    into, added = EpisodeStore(target), 0
    for key, record in EpisodeStore(source).records.items():
        if key not in into:
            into.append(record)
            added += 1
    return added


def repo_relative(path: Path) -> Path:
    """`path` relative to the repository when it lies inside it: printed outputs carry no machine path."""
    path = Path(path)
    return path.relative_to(REPO) if path.is_relative_to(REPO) else path


def closing_summary(notebook: str, out: Path, small: bool = False) -> str:
    """The notebook's last line: where its tables are, and the missing episodes with the command."""
    missing = missing_episodes(Path(out) / STORE)
    lines = [f"tables and figures: {repo_relative(out)}"]
    if missing:
        flags = " -p small true" if small else ""
        lines.append(f"{len(missing)} episodes are missing from these tables; run them (resumable) with\n"
                     f"  papermill notebooks/{notebook}.ipynb runs/{notebook}.ipynb -p run_missing true{flags}\n"
                     f"(add -p publish true to write figures/{notebook}/)")
    else:
        lines.append("no episode is missing")
    return "\n".join(lines)


NOT_CLASSIFIED = "no failure classified yet (run_missing=true re-runs the failed episodes)"


def metric_table(rows, index: str | list[str], empty: str, digits: int = 2):
    """Tidy rows (a DataFrame or a list of dicts with `metric` and `mean`) as one line per `index` and
    one column per metric, rounded to `digits`; the message `empty` when there are no rows yet."""
    import pandas as pd  # only notebooks tabulate; the library's import stays light

    frame = rows if isinstance(rows, pd.DataFrame) else pd.DataFrame(rows)
    if frame.empty:
        return empty
    return frame.pivot_table(index=index, columns="metric", values="mean").round(digits)
