"""Atomic file writes (a killed process never leaves a half-written file under the final name), the
dataset cache folder, and the log-and-checkpoint cadence of training loops."""
from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np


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


class StepCadence:
    """A training loop's bookkeeping after each step: the mean of the logged values every
    `log_every` steps appended to `<out_dir>/train_log.jsonl` (and printed with `progress`), and
    `save()` every `checkpoint_every` steps, at `stop` and once `time_limit` seconds have passed
    since it was made (then `done` says to stop: the run resumes from that checkpoint)."""

    def __init__(self, out_dir: Path, log_every: int, checkpoint_every: int, stop: int, save,
                 time_limit: float | None = None, progress: bool = True):
        self.path, self.log_every, self.checkpoint_every, self.stop = Path(out_dir) / "train_log.jsonl", log_every, \
            checkpoint_every, stop
        self.save, self.time_limit, self.progress = save, time_limit, progress
        self.began, self.values = time.perf_counter(), []

    def done(self, step: int, elapsed: float, **values: float) -> bool:
        """Record step `step`'s values (training seconds so far: `elapsed`); True if the run stops now."""
        self.values.append(values)
        if step % self.log_every == 0 or step == self.stop:
            line = dict(step=step, **{k: float(np.mean([v[k] for v in self.values])) for k in values},
                        seconds=round(elapsed, 1))
            with open(self.path, "a") as f:
                f.write(json.dumps(line) + "\n")
            if self.progress:
                print(line, flush=True)
            self.values = []
        out_of_time = self.time_limit is not None and time.perf_counter() - self.began > self.time_limit
        if step % self.checkpoint_every == 0 or step == self.stop or out_of_time:
            self.save()
        return out_of_time
