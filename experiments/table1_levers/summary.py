"""Per-task successes and success % (mean ± population std over complete seeds) of each lever store, as
a Markdown table (printed; `--out FILE` also writes it).
Usage: python experiments/table1_levers/summary.py [--out FILE] [STORE.jsonl ...] (default: every store here)."""
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

args = sys.argv[1:]
out = None
if args[:1] == ["--out"]:
    out, args = Path(args[1]), args[2:]
paths = [Path(p) for p in args] or sorted((Path(__file__).parent / "stores").glob("*.jsonl"))
lines = ["| store | task | method | success % | complete seeds | successes per task id | s / episode |",
         "|---|---|---|---|---|---|---|"]
for path in paths:
    cells = defaultdict(lambda: defaultdict(dict))
    seconds = defaultdict(list)
    for line in path.read_text().splitlines():
        r = json.loads(line)
        cells[(r["task"], r["method"])][r["seed"]][r["task_id"]] = r["success"]
        seconds[(r["task"], r["method"])].append(r["planning_seconds"])
    for (task, method), seeds in sorted(cells.items()):
        full = [np.mean(list(v.values())) for v in seeds.values() if len(v) == 5]
        per_task = defaultdict(list)
        for v in seeds.values():
            for t, s in v.items():
                per_task[t].append(s)
        tasks = " ".join(f"{t}: {int(sum(s))}/{len(s)}" for t, s in sorted(per_task.items()))
        value = f"{100 * np.mean(full):.0f} ± {100 * np.std(full):.0f}" if full else "—"
        lines.append(f"| {path.stem} | {task} | {method} | {value} | {len(full)} | {tasks} | "
                     f"{np.mean(seconds[(task, method)]):.1f} |")
text = "\n".join(lines) + "\n"
print(text, end="")
if out:
    out.write_text(text)
