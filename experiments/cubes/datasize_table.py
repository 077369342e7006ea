"""The cpu data size's effect on single cube: each method with models trained on OGBench's 1000
play episodes (planner, performer or both) beside the committed ones (300 episodes, Table 2's row).

    python experiments/cubes/datasize_table.py > experiments/cubes/datasize_single.md

Reads `stores/` (Table 2's single stores and `datasize_{planner,performer,both}_single.jsonl`, made
by the commands in README.md, fifth session); cells are per-seed success over the 5 tasks, mean ±
standard deviation over whole seeds (seeds in brackets), as in Table 2.
"""
import json
from pathlib import Path

from mctd.eval.sweep import seed_success
from mctd.eval.tables import cell_text, row

STORES = Path(__file__).parent / "stores"
METHODS = {"diffusion_forcing": "Diffusion Forcing", "mctd": "MCTD", "mctd_replanning": "MCTD-Replanning"}
COLUMNS = {  # column -> (store of its episodes, planner's data, performer's data)
    "cpu": ("{method}.jsonl", 300, 300),
    "planner": ("datasize_planner_single.jsonl", 1000, 300),
    "performer": ("datasize_performer_single.jsonl", 300, 1000),
    "both": ("datasize_both_single.jsonl", 1000, 1000),
}


def records(store: Path, method: str) -> list[dict]:
    if not store.exists():
        return []
    return [r for r in map(json.loads, store.read_text().splitlines()) if r["method"] == method]


heads = [f"planner {p} / performer {q} episodes" for _, p, q in COLUMNS.values()]
print("| method | " + " | ".join(heads) + " |")
print("|---" * (len(heads) + 1) + "|")
for method, label in METHODS.items():
    cells = []
    for store, _, _ in COLUMNS.values():
        success = seed_success(records(STORES / store.format(method=method), method))
        cells.append(cell_text(row("cube-single", label, "", "success", success)) if success else "—")
    print(f"| {label} | " + " | ".join(cells) + " |")
