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
