"""Ant episodes of a store, per (task, method, warp threshold, DDIM eta, goal frame): success per performer trial, the
best of 3 over the (task, seed)s with all three, where the failures go (ended fallen over; the last plan did
not reach the goal) and success per evaluation task (every trial).
Run from the repository root: python experiments/ant_maze/summary.py STORE"""
import json
import sys
from collections import defaultdict

import numpy as np

from mctd.eval.keys import completed

records = [json.loads(line) for line in open(sys.argv[1]) if '"antmaze-' in line]
groups = defaultdict(lambda: defaultdict(dict))
for r in records:
    name = (r["task"], r["method"], r["params"]["preset"], r["params"].get("warp_threshold"), r["params"].get("eta"),
            completed(r["task"], r["method"], r["params"]).get("goal_frame"))
    groups[name][(r["task_id"], r["seed"])][r["params"].get("performer_trial")] = r
for (task, method, preset, warp, eta, goal_frame), episodes in groups.items():
    played = [r for by_trial in episodes.values() for r in by_trial.values()]
    trials = sorted({r["params"].get("performer_trial") for r in played})
    per_trial = ", ".join(f"trial {t}: {np.mean([e[t]['success'] for e in episodes.values() if t in e]):.0%}"
                          for t in trials)
    full = [e for e in episodes.values() if len(e) == 3]
    best = f"; best of 3 {np.mean([max(r['success'] for r in e.values()) for e in full]):.0%} of {len(full)}" if full else ""
    failed = [r for r in played if not r["success"]]
    frame = f", goal_frame {goal_frame}" if goal_frame else ""
    print(f"{task} {method} ({preset}, warp_threshold {warp}, eta {eta}{frame}): {len(episodes)} (task, seed)s; {per_trial}{best}; "
          f"{len(failed)} failed episodes: {sum(bool(r.get('fallen')) for r in failed)} ended fallen over, "
          f"{sum(r['last_plan_value'] <= 0 for r in failed)} without a goal-reaching last plan; median episode "
          f"{np.median([r['episode_seconds'] for r in played]):.1f} s")
    by_task = defaultdict(list)
    for r in played:
        by_task[r["task_id"]].append(r["success"])
    print("  per task (every trial): " + ", ".join(f"{t}: {np.mean(v):.0%} of {len(v)}" for t, v in sorted(by_task.items())))
