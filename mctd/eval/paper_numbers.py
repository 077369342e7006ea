"""Numbers quoted from the paper (Yoon et al., ICML 2025), only ever written as `source = paper` rows.

Every table: task -> method (column label) -> (success mean %, std %), 10 seeds of 5 tasks each.
"""
from __future__ import annotations

TABLE1_POINTMAZE = {  # Table 1 ("Long-Horizon Maze Results"), point-maze rows
    "pointmaze-medium": {"Diffuser": (58, 6), "Diffuser-Replanning": (60, 0), "Diffuser-Random Search": (60, 9),
                         "Diffusion Forcing": (65, 16), "MCTD": (100, 0)},
    "pointmaze-large": {"Diffuser": (44, 8), "Diffuser-Replanning": (40, 0), "Diffuser-Random Search": (34, 13),
                        "Diffusion Forcing": (74, 9), "MCTD": (98, 6)},
    "pointmaze-giant": {"Diffuser": (0, 0), "Diffuser-Replanning": (0, 0), "Diffuser-Random Search": (4, 8),
                        "Diffusion Forcing": (50, 10), "MCTD": (100, 0)},
}

GOAL_INPAINTING = {  # Appendix table "Comparison Results with Goal-Inpainting Diffuser", point-maze rows
    "pointmaze-medium": {"Diffuser": (58, 6), "Diffuser-Replanning": (60, 0), "Diffuser (goal inpainting)": (84, 8),
                         "Diffuser-Replanning (goal inpainting)": (80, 9), "MCTD": (100, 0)},
    "pointmaze-large": {"Diffuser": (44, 8), "Diffuser-Replanning": (40, 0), "Diffuser (goal inpainting)": (94, 9),
                        "Diffuser-Replanning (goal inpainting)": (84, 17), "MCTD": (98, 6)},
    "pointmaze-giant": {"Diffuser": (0, 0), "Diffuser-Replanning": (0, 0), "Diffuser (goal inpainting)": (30, 16),
                        "Diffuser-Replanning (goal inpainting)": (34, 21), "MCTD": (100, 0)},
}
TABLE1_ANTMAZE = {  # Table 1, ant-maze rows (each the best of 3 performer trials per task and seed, Appendix)
    "antmaze-medium": {"Diffuser": (36, 15), "Diffuser-Replanning": (40, 18), "Diffuser-Random Search": (48, 10),
                       "Diffusion Forcing": (90, 10), "MCTD": (100, 0)},
    "antmaze-large": {"Diffuser": (14, 16), "Diffuser-Replanning": (26, 13), "Diffuser-Random Search": (20, 0),
                      "Diffusion Forcing": (57, 6), "MCTD": (98, 6)},
    "antmaze-giant": {"Diffuser": (0, 0), "Diffuser-Replanning": (0, 0), "Diffuser-Random Search": (4, 8),
                      "Diffusion Forcing": (24, 12), "MCTD": (94, 9)},
}
GOAL_INPAINTING_ANTMAZE = {  # the goal-inpainting table's ant-maze rows (best of 3 performer trials)
    "antmaze-medium": {"Diffuser": (36, 15), "Diffuser-Replanning": (40, 18), "Diffuser (goal inpainting)": (100, 0),
                       "Diffuser-Replanning (goal inpainting)": (94, 9), "MCTD": (100, 0)},
    "antmaze-large": {"Diffuser": (14, 16), "Diffuser-Replanning": (26, 13), "Diffuser (goal inpainting)": (86, 9),
                      "Diffuser-Replanning (goal inpainting)": (66, 13), "MCTD": (98, 6)},
    "antmaze-giant": {"Diffuser": (0, 0), "Diffuser-Replanning": (0, 0), "Diffuser (goal inpainting)": (12, 10),
                      "Diffuser-Replanning (goal inpainting)": (20, 0), "MCTD": (94, 9)},
}
STITCH = {  # Appendix table "Short-Horizon (Stitch) Maze Results"
    "pointmaze-medium-stitch": {"Diffuser-Replanning": (76, 12), "Diffusion Forcing": (53, 16), "MCTD-Replanning": (90, 14)},
    "pointmaze-large-stitch": {"Diffuser-Replanning": (34, 16), "Diffusion Forcing": (20, 0), "MCTD-Replanning": (20, 0)},
}

TABLE2_CUBES = {  # Table 2 ("Robot Arm Cube Manipulation Results"); the parenthetical MCTD-Replanning
    # values (a DQL performer trained only on single-cube data) as their own column
    "cube-single": {"Diffuser": (78, 23), "Diffuser-Replanning": (92, 13), "Diffusion Forcing": (100, 0),
                    "MCTD": (98, 6), "MCTD-Replanning": (100, 0)},
    "cube-double": {"Diffuser": (12, 10), "Diffuser-Replanning": (12, 13), "Diffusion Forcing": (18, 11),
                    "MCTD": (22, 11), "MCTD-Replanning": (50, 16), "MCTD-Replanning (single-cube performer)": (78, 11)},
    "cube-triple": {"Diffuser": (8, 10), "Diffuser-Replanning": (4, 8), "Diffusion Forcing": (16, 8),
                    "MCTD": (0, 0), "MCTD-Replanning": (6, 9), "MCTD-Replanning (single-cube performer)": (40, 21)},
    "cube-quadruple": {"Diffuser": (0, 0), "Diffuser-Replanning": (0, 0), "Diffusion Forcing": (0, 0),
                       "MCTD": (0, 0), "MCTD-Replanning": (0, 0), "MCTD-Replanning (single-cube performer)": (24, 8)},
}
TABLE3_VISUAL = {  # Table 3 ("Visual Pointmaze Results")
    "visual-pointmaze-medium": {"Diffuser": (8, 13), "Diffuser-Replanning": (8, 10), "Diffusion Forcing": (66, 32),
                                "MCTD": (82, 18), "MCTD-Replanning": (90, 9)},
    "visual-pointmaze-large": {"Diffuser": (0, 0), "Diffuser-Replanning": (0, 0), "Diffusion Forcing": (8, 12),
                               "MCTD": (0, 0), "MCTD-Replanning": (20, 21)},
}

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
    "uct_weight": {  # appendix "UCT Hyperparameter Ablation" (success only; it also gives time, searches)
        "pointmaze-medium": {"W=0": (88, 13), "W=1.41421": (100, 0), "W=3": (100, 0), "W=5": (98, 6), "W=10": (98, 6)},
        "pointmaze-large": {"W=0": (90, 10), "W=1.41421": (98, 6), "W=3": (100, 0), "W=5": (98, 6), "W=10": (100, 0)},
        "pointmaze-giant": {"W=0": (82, 14), "W=1.41421": (100, 0), "W=3": (98, 6), "W=5": (100, 0), "W=10": (100, 0)},
    },
    "jumpiness": {  # appendix "Jumpiness Scale Ablation" (success only)
        "pointmaze-medium": {"C=1": (100, 0), "C=5": (100, 0), "C=10": (98, 6), "C=20": (100, 0), "C=50": (100, 0),
                             "one-shot": (100, 0)},
        "pointmaze-large": {"C=1": (100, 0), "C=5": (100, 0), "C=10": (100, 0), "C=20": (98, 6), "C=50": (94, 13),
                            "one-shot": (63, 39)},
        "pointmaze-giant": {"C=1": (100, 0), "C=5": (98, 6), "C=10": (100, 0), "C=20": (100, 0), "C=50": (88, 16),
                            "one-shot": (10, 21)},
    },
}
PAPER_TABLES = dict(table1_pointmaze=TABLE1_POINTMAZE, goal_inpainting=GOAL_INPAINTING, stitch=STITCH,
                    table1_antmaze=TABLE1_ANTMAZE, goal_inpainting_antmaze=GOAL_INPAINTING_ANTMAZE,
                    table2_cubes=TABLE2_CUBES, table3_visual=TABLE3_VISUAL, **ABLATIONS)


def paper_rows(table: str, tasks: list[str], methods: list[str] | None = None) -> list[dict]:
    """The paper's success rows of `table` for `tasks` (and only `methods`' columns, if given)."""
    rows = []
    for task in tasks:
        for method, (mean, std) in PAPER_TABLES.get(table, {}).get(task, {}).items():
            if methods is None or method in methods:
                rows.append(dict(task=task, method=method, setting="paper", metric="success",
                                 mean=mean / 100, std=std / 100, n=10, source="paper"))
    return rows
