"""Helpers every notebook's first cell uses: parse papermill parameters, pick small-mode outputs.

papermill `-p` passes strings ("true", "[1, 2]"); `parameters(...)` parses each value to the type of
its default and rejects unknown names, so `-p small false` really is False.
"""
from __future__ import annotations

from pathlib import Path

from mctd.config import parse_value
from mctd.errors import choice

REPO = Path(__file__).resolve().parent.parent
SMALL_OUT = REPO / "runs" / "small"   # small mode never writes into the tracked figures/


def parameters(given: dict, types: dict) -> dict:
    """Parse notebook parameters `given` ({name: value}) against `types` ({name: type})."""
    out = {}
    for name, value in given.items():
        if name not in types:
            raise choice("notebook parameter", name, types)
        out[name] = parse_value(name, value, types[name])
    return out


def output_dir(notebook: str, small: bool, out_dir: str | None = None) -> Path:
    """figures/<notebook>/ for real runs, runs/small/<notebook>/ in small mode (unless given)."""
    if out_dir:
        path = Path(out_dir)
        return path if path.is_absolute() else REPO / path
    return (SMALL_OUT if small else REPO / "figures") / notebook
