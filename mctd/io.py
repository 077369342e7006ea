"""Atomic file writes: a killed process never leaves a half-written file under the final name."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def atomic_path(final: Path):
    """Return a temporary path beside `final`; rename it with `commit(tmp, final)` once complete."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=final.name + ".", suffix=".tmp", dir=final.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; published files get the usual permissions
    return Path(tmp)


def commit(tmp: Path, final: Path) -> None:
    """fsync `tmp` and atomically move it to `final` (POSIX rename is atomic on one filesystem)."""
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, final)


def write_json(path: Path, obj) -> None:
    """Write JSON atomically."""
    tmp = atomic_path(path)
    try:
        tmp.write_text(json.dumps(obj, indent=2, sort_keys=True) + "\n")
        commit(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def cache_dir() -> Path:
    """Where generated datasets live: $MCTD_CACHE, else $XDG_CACHE_HOME/mctd, else ~/.cache/mctd."""
    env = os.environ.get("MCTD_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "mctd"


def trim_log(path: Path, step: int) -> None:
    """Drop the lines of a JSON-lines training log written after `step` (a resumed run rewrites them)."""
    path = Path(path)
    if not path.exists():
        return
    kept = [x for x in path.read_text().splitlines() if x.strip() and json.loads(x)["step"] <= step]
    tmp = atomic_path(path)
    tmp.write_text("".join(x + "\n" for x in kept))
    commit(tmp, path)
