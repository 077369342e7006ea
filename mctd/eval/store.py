"""A persistent, append-only store of episode records (JSON lines) that survives a kill.

Each record has a `key` (task, method, parameter hash, task id, seed; `mctd.eval.keys`) and is
indexed by the key it answers to now (`keys.live_key`). Appends are flushed and
fsynced line by line; a line cut off by a kill is ignored on load, so a rerun resumes where the
sweep stopped and never duplicates a finished episode. A record appended with `supersede` replaces
the one stored under its key (a re-made classification): the last line with a key is the one read.

A store can read through other stores (`read_also`): an episode one of them holds under the same
key is that episode, not run again and not copied (05's base cells are Table 1's episodes).
"""
from __future__ import annotations

import json
import os
from collections import defaultdict
from pathlib import Path

from mctd.eval.keys import live_key

# Episodes a sweep wanted but did not run (run_missing=False), per store file, for this process:
# the notebooks' closing line counts them and names the command that runs them.
_MISSING: dict[Path, set[str]] = defaultdict(set)


class EpisodeStore:
    def __init__(self, path: Path, read_also: list[Path] = ()):
        """The store at `path` (appended to); `read_also`: stores only read (those that exist)."""
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.records: dict[str, dict] = {}
        self.others = [EpisodeStore(p) for p in dict.fromkeys(Path(p).resolve() for p in read_also)
                       if p.exists() and p != self.path.resolve()]
        if self.path.exists():
            raw = self.path.read_bytes()
            lines = raw.split(b"\n")
            complete = lines[:-1] if not raw.endswith(b"\n") else lines
            for line in complete:
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line torn by a kill mid-write
                self.records[live_key(rec)] = rec
            if not raw.endswith(b"\n") and raw:
                # Drop the torn tail so the next append starts on a fresh line.
                with open(self.path, "r+b") as f:
                    f.truncate(raw.rfind(b"\n") + 1)

    def __contains__(self, key: str) -> bool:
        return self.get(key) is not None

    def get(self, key: str) -> dict | None:
        """The record answering to `key`: this store's own, else the first read-through store's."""
        if key in self.records:
            return self.records[key]
        return next((o.records[key] for o in self.others if key in o.records), None)

    def __len__(self) -> int:
        return len(self.records)

    def append(self, record: dict, supersede: bool = False) -> None:
        """Add `record` (fsynced), unless one with its key is stored; `supersede`: add it anyway, in
        place of that one (the store's last line with a key is the one read)."""
        if live_key(record) in self and not supersede:
            return
        with open(self.path, "a") as f:
            f.write(json.dumps(record, sort_keys=True) + "\n")
            f.flush()
            os.fsync(f.fileno())
        self.records[live_key(record)] = record

    def mark_missing(self, key: str) -> None:
        """Note that a sweep over this store wanted `key` and left it unrun."""
        _MISSING[self.path.resolve()].add(key)

    def select(self, **match) -> list[dict]:
        return [r for r in self.records.values() if all(r.get(k) == v for k, v in match.items())]


def missing_episodes(path: Path) -> set[str]:
    """Keys wanted from the store at `path` in this process and still not in it."""
    path = Path(path).resolve()
    have = EpisodeStore(path).records if path.exists() else {}
    return {k for k in _MISSING.get(path, ()) if k not in have}
