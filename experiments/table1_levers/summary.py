"""Per-task successes and success % (mean ± population std over complete seeds) of each lever store.
Usage: python experiments/table1_levers/summary.py [STORE.jsonl ...] (default: every store here)."""
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

paths = [Path(p) for p in sys.argv[1:]] or sorted((Path(__file__).parent / "stores").glob("*.jsonl"))
for path in paths:
    cells = defaultdict(lambda: defaultdict(dict))
    for line in path.read_text().splitlines():
        r = json.loads(line)
        cells[(r["task"], r["method"])][r["seed"]][r["task_id"]] = r["success"]
    for (task, method), seeds in sorted(cells.items()):
        full = [np.mean(list(v.values())) for v in seeds.values() if len(v) == 5]
        per_task = defaultdict(list)
        for v in seeds.values():
            for t, s in v.items():
                per_task[t].append(s)
        tasks = " ".join(f"t{t}:{int(sum(s))}/{len(s)}" for t, s in sorted(per_task.items()))
        print(f"{path.stem}: {task} {method}: {100 * np.mean(full) if full else float('nan'):.0f} ± "
              f"{100 * np.std(full) if full else float('nan'):.0f} % ({len(full)} seeds); {tasks}")
