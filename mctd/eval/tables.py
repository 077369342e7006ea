"""Tidy result tables: `<name>.csv` (task,method,setting,metric,mean,std,n,source) + `<name>.md`.

`source` is "ours" for numbers our runs produced and "paper" for numbers quoted from the paper;
the paper's numbers never appear under "ours". `std` is the population standard deviation over
the `n` values aggregated (documented per table by whoever builds the rows).
"""
from __future__ import annotations

import csv
import io
import shutil
from pathlib import Path

import numpy as np

from mctd.io import atomic_path, commit

COLUMNS = ("task", "method", "setting", "metric", "mean", "std", "n", "source")


def row(task: str, method: str, setting: str, metric: str, values, source: str = "ours") -> dict:
    """Aggregate `values` (a list of per-episode or per-sample numbers) into one tidy row."""
    v = np.asarray(values, dtype=float)
    return dict(task=task, method=method, setting=setting, metric=metric, mean=float(v.mean()),
                std=float(v.std()), n=int(v.size), source=source)


def binomial_row(task: str, method: str, setting: str, success: float, n: int) -> dict:
    """A success rate over `n` trials as a tidy row, its std the binomial standard error
    sqrt(p (1 - p) / n) (named in `setting`)."""
    return dict(task=task, method=method, setting=f"{setting}; std: binomial standard error", metric="success",
                mean=success, std=(success * (1 - success) / n) ** 0.5, n=n, source="ours")


def copy_committed(committed: Path, out_dir: Path, names: tuple[str, ...]) -> None:
    """Copy the files `names` of a committed table from the folder `committed` into `out_dir`
    (a run that shows a measurement instead of making it; nothing to do when they are the same folder)."""
    out_dir = Path(out_dir)
    if Path(committed).resolve() != out_dir.resolve():
        out_dir.mkdir(parents=True, exist_ok=True)
        for name in names:
            shutil.copyfile(Path(committed) / name, out_dir / name)


def write_text(path: Path, text: str) -> None:
    tmp = atomic_path(path)
    try:
        tmp.write_text(text)
        commit(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def markdown(rows: list[dict], percent: tuple[str, ...] = ()) -> str:
    """One line per row as a Markdown table; metrics named in `percent` print as 'mean +- std' in %."""
    lines = ["| task | method | setting | metric | value | n | source |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        scale, unit = (100.0, "%") if r["metric"] in percent else (1.0, "")
        value = f"{r['mean'] * scale:.1f} ± {r['std'] * scale:.1f}{unit}" if r["n"] > 1 else f"{r['mean'] * scale:.3g}{unit}"
        lines.append(f"| {r['task']} | {r['method']} | {r['setting']} | {r['metric']} | {value} | {r['n']} | {r['source']} |")
    return "\n".join(lines) + "\n"


def write_table(rows: list[dict], directory: Path, name: str, percent: tuple[str, ...] = ()) -> Path:
    """Write `<directory>/<name>.csv` and `.md` atomically; return the CSV path."""
    directory = Path(directory)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: r[k] for k in COLUMNS})
    write_text(directory / f"{name}.csv", buf.getvalue())
    write_text(directory / f"{name}.md", markdown(rows, percent))
    return directory / f"{name}.csv"


def read_table(path: Path) -> list[dict]:
    """The rows of a tidy CSV written by `write_table` (numbers parsed back)."""
    with open(path) as f:
        return [dict(r, mean=float(r["mean"]), std=float(r["std"]), n=int(r["n"])) for r in csv.DictReader(f)]


def cell_text(r: dict | None, percent: bool = True) -> str:
    """One table cell as the paper prints it: 'mean ± std (n)' (in % if `percent`), '—' for no row."""
    if r is None:
        return "—"
    scale = 100.0 if percent else 1.0
    return f"{r['mean'] * scale:.0f} ± {r['std'] * scale:.0f} ({r['n']})"


def wide_markdown(rows: list[dict], metric: str = "success", percent: bool = True) -> str:
    """One metric as the paper prints it: a row per (task, source), a column per method, cells
    'mean ± std (n)' in % ('—' where a cell has no row); tasks, methods and sources in first-seen order."""
    cells = {(r["task"], r["source"], r["method"]): r for r in rows if r["metric"] == metric}
    tasks = list(dict.fromkeys(t for t, _, _ in cells))
    sources = list(dict.fromkeys(s for _, s, _ in cells))
    methods = list(dict.fromkeys(m for _, _, m in cells))
    lines = ["| task | " + " | ".join(methods) + " |", "|---" * (len(methods) + 1) + "|"]
    for task in tasks:
        for source in sources:
            if not any((task, source, m) in cells for m in methods):
                continue
            out = [cell_text(cells.get((task, source, m)), percent) for m in methods]
            lines.append(f"| {task.removeprefix('pointmaze-')} ({source}) | " + " | ".join(out) + " |")
    return "\n".join(lines) + "\n"
