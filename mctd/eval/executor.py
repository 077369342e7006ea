"""Who plays a sweep's missing episodes: this process in order ("sequential", the default) or Ray's
workers ("ray": a local Ray instance with `workers` CPUs, or the cluster at `address`).

`--executor` (CLI) and the notebooks' `executor` / `workers` / `ray_address` parameters name one;
`use` makes it this process's, and `run_sweep` reads `current` when it is given none.
"""
from __future__ import annotations

from dataclasses import dataclass

from mctd.errors import ConfigError, choice

EXECUTORS = ("sequential", "ray")


@dataclass(frozen=True)
class Executor:
    """kind: one of EXECUTORS. address: a Ray cluster ("auto", "ray://head:10001", "10.0.0.1:6379");
    None starts a local Ray instance (kind "ray" only). workers: episode workers, one CPU and one
    torch thread each (None: every CPU Ray offers). retries: times a job whose worker died (killed,
    out of memory, node lost) is handed to another worker before it is reported missing."""
    kind: str = "sequential"
    address: str | None = None
    workers: int | None = None
    retries: int = 2

    def __post_init__(self):
        if self.kind not in EXECUTORS:
            raise choice("executor", self.kind, EXECUTORS)
        if self.kind == "sequential" and (self.address or self.workers):
            raise ConfigError(f"a Ray address ({self.address!r}) or worker count ({self.workers!r}) needs "
                              f"executor 'ray', not 'sequential'")
        if self.workers is not None and (isinstance(self.workers, bool) or int(self.workers) < 1):
            raise ConfigError(f"workers must be a count >= 1 (or None: every CPU Ray offers), got {self.workers!r}")
        if int(self.retries) < 0:
            raise ConfigError(f"retries must be >= 0, got {self.retries!r}")


_current = Executor()


def use(kind: str = "sequential", address: str | None = None, workers: int | None = None) -> Executor:
    """Make this executor (checked) the one sweeps use when given none."""
    global _current
    _current = Executor(kind, address, workers)
    return _current


def current() -> Executor:
    return _current
