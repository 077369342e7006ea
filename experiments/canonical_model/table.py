"""Summarise the canonical-model experiment (run.sh) into table.md: MCTD success per candidate.

Usage: python experiments/canonical_model/table.py
"""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import seed_success

HERE = Path(__file__).resolve().parent


def main() -> None:
    records = {}  # by key: an episode run into two stores counts once
    for path in sorted((HERE / "stores").glob("*.jsonl")):
        records.update(EpisodeStore(path).records)
    groups = defaultdict(list)
    for r in records.values():
        groups[(r["task"], r["params"]["preset"], r["params"]["eta"])].append(r)
    lines = ["# MCTD success by candidate planning model (experiments/canonical_model/run.sh)", "",
             "500 searches, stop at the first goal-reaching simulation (the release's rule), 5 tasks per seed;",
             "success % as mean ± population std over seeds (n seeds).", "",
             "| maze | preset | checkpoint step | DDIM eta | success % | n | s / episode |", "|---|---|---|---|---|---|---|"]
    for (task, preset, eta), recs in sorted(groups.items()):
        per_seed = seed_success(recs)
        lines.append(f"| {task.removeprefix('pointmaze-')} | {preset} | {recs[0]['params']['checkpoint_step']} | {eta:g} | "
                     f"{100 * np.mean(per_seed):.0f} ± {100 * np.std(per_seed):.0f} | {len(per_seed)} | "
                     f"{np.mean([r['episode_seconds'] for r in recs]):.1f} |")
    (HERE / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
