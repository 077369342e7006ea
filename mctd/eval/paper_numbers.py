"""Numbers quoted from the paper (Yoon et al., ICML 2025), only ever written as `source = paper` rows.

Table 1 ("Long-Horizon Maze Results"), point-maze rows: success rate in %, mean and std over 10 seeds
(5 tasks each).
"""
from __future__ import annotations

TABLE1_POINTMAZE = {  # task -> method -> (mean %, std %)
    "pointmaze-medium": {"Diffuser": (58, 6), "Diffuser-Replanning": (60, 0), "Diffuser-Random Search": (60, 9),
                         "Diffusion Forcing": (65, 16), "MCTD": (100, 0)},
    "pointmaze-large": {"Diffuser": (44, 8), "Diffuser-Replanning": (40, 0), "Diffuser-Random Search": (34, 13),
                        "Diffusion Forcing": (74, 9), "MCTD": (98, 6)},
    "pointmaze-giant": {"Diffuser": (0, 0), "Diffuser-Replanning": (0, 0), "Diffuser-Random Search": (4, 8),
                        "Diffusion Forcing": (50, 10), "MCTD": (100, 0)},
}


def table1_rows(tasks: list[str], methods: list[str]) -> list[dict]:
    rows = []
    for task in tasks:
        for method, (mean, std) in TABLE1_POINTMAZE.get(task, {}).items():
            if method in methods:
                rows.append(dict(task=task, method=method, setting="paper", metric="success",
                                 mean=mean / 100, std=std / 100, n=10, source="paper"))
    return rows

# Sec. 5.6 ablation tables: table -> task -> column label -> (mean %, std %).
ABLATIONS = {
    "greedy_search": {
        "pointmaze-medium": {"5 children": (62, 6), "10 children": (58, 11), "15 children": (60, 0), "20 children": (60, 0)},
        "pointmaze-large": {"5 children": (40, 0), "10 children": (40, 0), "15 children": (40, 0), "20 children": (40, 0)},
        "pointmaze-giant": {"5 children": (0, 0), "10 children": (0, 0), "15 children": (0, 0), "20 children": (0, 0)},
    },
    "meta_action_sets": {
        "pointmaze-medium": {"Set 1": (88, 16), "Set 2": (100, 0), "Set 3": (100, 0), "Set 4": (98, 6), "Set 5": (100, 0)},
        "pointmaze-large": {"Set 1": (44, 15), "Set 2": (98, 6), "Set 3": (90, 0), "Set 4": (80, 0), "Set 5": (100, 0)},
        "pointmaze-giant": {"Set 1": (54, 23), "Set 2": (100, 0), "Set 3": (100, 0), "Set 4": (74, 18), "Set 5": (100, 0)},
    },
    "subplan_count": {  # large only; the paper also gives run time (s) and search counts
        "pointmaze-large": {"S=1": (80, 0), "S=3": (90, 10), "S=5": (100, 0), "S=20": (92, 10)},
    },
    "causal_denoising": {
        "pointmaze-medium": {"DFwoCD": (44, 22), "DF": (40, 21), "MCTDwoCD": (87, 16), "MCTD": (100, 0)},
        "pointmaze-large": {"DFwoCD": (50, 14), "DF": (55, 20), "MCTDwoCD": (78, 6), "MCTD": (98, 6)},
        "pointmaze-giant": {"DFwoCD": (8, 10), "DF": (34, 16), "MCTDwoCD": (18, 11), "MCTD": (100, 0)},
    },
}


def ablation_rows(name: str, tasks: list[str]) -> list[dict]:
    """The paper's success rows of ablation `name` for `tasks` (none where the paper has none)."""
    rows = []
    for task in tasks:
        for label, (mean, std) in ABLATIONS.get(name, {}).get(task, {}).items():
            rows.append(dict(task=task, method=label, setting="paper", metric="success",
                             mean=mean / 100, std=std / 100, n=10, source="paper"))
    return rows
