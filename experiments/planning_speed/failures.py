"""Where a candidate's failed Table 1 Fast-MCTD episodes go (mctd.sections.maze_failures classes),
re-run with plans kept: python experiments/planning_speed/failures.py PRESET MAZE
Writes failures_<preset>/ (its episodes.jsonl links to the candidate's store)."""
from __future__ import annotations

import sys
from pathlib import Path

from mctd.sections.maze import table_columns
from mctd.sections.maze_failures import failure_section

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    preset, maze = sys.argv[1], sys.argv[2]
    out = HERE / f"failures_{preset}"
    out.mkdir(exist_ok=True)
    if not (out / "episodes.jsonl").exists():
        (out / "episodes.jsonl").symlink_to(Path("..") / "stores" / f"{preset}_{maze}.jsonl")
    columns = [c for c in table_columns("table1_pointmaze") if c[0] == "Fast-MCTD (tuned)"]
    failure_section(preset, [maze], [1, 2, 3, 4, 5], list(range(10)), out, columns=columns,
                    checkpoints_root=HERE.parents[1] / "runs" / "candidates")
    print((out / "mctd_failures.md").read_text())
