"""Provenance written beside every regenerated table: what produced these numbers."""
from __future__ import annotations

import datetime
import os
import platform
import subprocess
import sys
from pathlib import Path

import torch

from mctd.io import write_json


# What a table's numbers depend on: a change here (uncommitted) marks the revision "+dirty". The
# tables and episode stores a run writes are its outputs and do not.
INPUTS = ("mctd", "params", "checkpoints", "pyproject.toml", "environment.lock")
_COMMAND: list[str] = []


def set_command(command: str) -> None:
    """Record what produced this process's tables (a notebook and its parameters); default: argv."""
    _COMMAND[:] = [command]


def command() -> str:
    return _COMMAND[0] if _COMMAND else " ".join(["python"] + sys.argv)


def git_revision(root: Path = Path(__file__).resolve().parents[2]) -> str:
    """HEAD, with "+dirty" when an input (INPUTS) differs from it or is new and not yet committed."""
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", *INPUTS], cwd=root,
                               capture_output=True, text=True, check=True).stdout.strip()
        return rev + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


# The revision whose code this process runs: read when the module is first imported (a run imports
# it before it starts), not when a long run writes its tables hours later.
STARTED_AT = git_revision()


def machine() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return dict(cpu=cpu, cores=os.cpu_count(), torch_threads=torch.get_num_threads(),
                python=platform.python_version(), torch=torch.__version__, platform=platform.platform())


def store_names(paths) -> list[str]:
    """Episode stores as a provenance names them: `section/file` (a machine's own paths left out)."""
    return [f"{Path(p).parent.name}/{Path(p).name}" for p in paths]


def write_provenance(path: Path, parameters: dict, wall_seconds: float, **extra) -> None:
    write_json(Path(path), dict(git_revision=STARTED_AT, date=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                                machine=machine(), command=command(), parameters=parameters, wall_seconds=round(wall_seconds, 1), **extra))
