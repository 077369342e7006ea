"""Table 1's columns at J's two start spans, from the episodes stored (issue 42: the stage that differs).

J holds the first `start_frames` planned frames at the start: 10 (the point maze's default until
issue 42's flip, 50 env steps on the sparse models) against the release's 10 env steps (2 frames at
stride 5, `maze_plans.release_start_frames`, the default since). Columns at the release's span ran
with `sweep --set METHOD.start_frames=2` into the same store; this prints, per task and method, each span's success
over the episodes it has (mean ± population std over seeds, 5 tasks a seed) and the seeds, only for
the settings that differ in nothing but the span.

    python experiments/table1_levers/start_span.py [STORE]
"""
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from mctd.eval.keys import completed, setting_hash
from mctd.eval.store import EpisodeStore


def main() -> None:
    store = EpisodeStore(Path(sys.argv[1] if len(sys.argv) > 1 else "figures/01_maze/episodes.jsonl"))
    groups = defaultdict(lambda: defaultdict(dict))   # (task, method, rest of the setting) -> span -> {(id, seed): success}
    for rec in store.records.values():
        if "params" not in rec or not rec["task"].startswith("pointmaze-"):
            continue
        params = completed(rec["task"], rec["method"], rec["params"])
        span = params["guidance"]["start_frames"]
        rest = setting_hash(rec["task"], rec["method"], dict(params, guidance=dict(params["guidance"], start_frames=0)))
        label = ", ".join(f"{k}={params[k]}" for k in ("eta", "gradient_every") if k in params)  # tells the tuned rows apart
        groups[(rec["task"], rec["method"], label, rest)][span][(rec["task_id"], rec["seed"])] = rec["success"]
    for (task, method, label, _), spans in sorted(groups.items()):
        if len(spans) < 2:
            continue
        cells = []
        for span, episodes in sorted(spans.items()):
            by_seed = defaultdict(list)
            for (_, seed), success in episodes.items():
                by_seed[seed].append(success)
            rates = [100 * np.mean(v) for v in by_seed.values() if len(v) == 5]
            cells.append(f"span {span}: {np.mean(rates):.0f} ± {np.std(rates):.0f} ({len(rates)} seeds)" if rates
                         else f"span {span}: no complete seed")
        print(f"{task:18s} {method + ' (' + label + ')':40s} " + " | ".join(cells))


if __name__ == "__main__":
    main()
