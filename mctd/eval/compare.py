"""Compare a rebuilt table with the committed one (issue 36: a first run verifies, it does not overwrite).

Tables are the tidy CSVs every notebook writes (`mctd.eval.tables.COLUMNS`); a cell is one
(task, method, setting, metric, source) row and its value is "mean ± std (n)". `compare_tables`
says per table whether it is identical, and otherwise which cells differ (old -> new), which are
new and which are gone.
"""
from __future__ import annotations

from pathlib import Path

from mctd.eval.tables import read_table

CELL = ("task", "method", "setting", "metric", "source")


def read_cells(path: Path) -> dict[tuple, str]:
    return {tuple(r[k] for k in CELL): f"{r['mean']:.4g} ± {r['std']:.3g} ({r['n']})" for r in read_table(path)}


def compare_table(committed: Path, rebuilt: Path) -> dict:
    """{'table', 'identical', 'changed': [(cell, old, new)], 'added': [...], 'removed': [...]}."""
    old, new = read_cells(committed), read_cells(rebuilt)
    changed = [(c, old[c], new[c]) for c in old if c in new and old[c] != new[c]]
    added, removed = sorted(set(new) - set(old)), sorted(set(old) - set(new))
    return dict(table=committed.stem, identical=not (changed or added or removed), changed=changed,
                added=[(c, new[c]) for c in added], removed=[(c, old[c]) for c in removed])


COMMITTED_MARK = ".committed"  # beside a rebuilt table's place: the run showed the committed table


def compare_folders(committed: Path, rebuilt: Path) -> list[dict]:
    """Every committed table (*.csv) of a notebook against the rebuilt folder's. A table the run
    showed as committed (a `<table>.committed` mark there: measuring it is `run_missing`'s work) is
    neither identical nor different (`identical` None); one the rebuild lost counts as every cell
    removed."""
    out = []
    for path in sorted(Path(committed).glob("*.csv")):
        other = Path(rebuilt) / path.name
        if other.exists():
            out.append(compare_table(path, other))
        elif (Path(rebuilt) / f"{path.stem}{COMMITTED_MARK}").exists():
            out.append(dict(table=path.stem, identical=None, changed=[], added=[], removed=[], committed=True))
        else:
            out.append(dict(table=path.stem, identical=False, changed=[], added=[],
                            removed=list(read_cells(path).items()), missing=True))
    return out


def report_lines(results: list[dict], limit: int = 8) -> list[str]:
    """One line per table ("identical" or counts), then up to `limit` differing cells each."""
    lines = []
    for r in results:
        if r["identical"]:
            lines.append(f"{r['table']}: identical")
            continue
        if r.get("committed"):
            lines.append(f"{r['table']}: shown as committed (a default run does not measure it; FULL=true does)")
            continue
        what = "not rebuilt" if r.get("missing") else (f"{len(r['changed'])} changed, {len(r['added'])} new, "
                                                       f"{len(r['removed'])} gone")
        lines.append(f"{r['table']}: {what}")
        shown = [f"  {' / '.join(c[:4])}: {a} -> {b}" for c, a, b in r["changed"]]
        shown += [f"  {' / '.join(c[:4])}: new {v}" for c, v in r["added"]]
        shown += [f"  {' / '.join(c[:4])}: gone (was {v})" for c, v in r["removed"]]
        lines += shown[:limit] + ([f"  ... {len(shown) - limit} more"] if len(shown) > limit else [])
    return lines
