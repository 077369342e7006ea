"""The visual maze's performer measured alone: held-out dataset trajectories replayed as plans.

A segment of `horizon` env steps of a validation episode becomes a plan of its latents every
`frame_stride` steps (what a planner hands the inverse dynamics); the ball is placed at the
segment's start and the task's performer follows the plan for `horizon` steps. It reaches the
segment's last position if it comes within `radius` (the env's success radius, 1.0) of it.
"""
from __future__ import annotations

import numpy as np


def replay_report(task, data: dict, segments: int = 100, horizon: int | None = None, radius: float = 1.0,
                  seed: int = 0) -> dict:
    """Replay `segments` random validation segments (`data`: {"z", "positions"} (E, T, .)) with the
    task's performer; the fraction reaching the segment's end, and the final distances."""
    horizon = int(horizon or task.horizon)
    s = task.frame_stride
    rng = np.random.default_rng(seed)
    z, positions = data["z"], data["positions"]
    env = task.make_env(terminate_at_goal=False)
    reached, final = [], []
    try:
        for k in range(segments):
            e = int(rng.integers(len(z)))
            t0 = int(rng.integers(z.shape[1] - horizon))
            task.reset(env, 1, seed=seed * 100_003 + k)
            frame = env.place(positions[e, t0])
            plan = z[e, t0 + s:t0 + horizon + 1:s]
            end, closest = positions[e, t0 + horizon], np.inf
            for t in range(horizon):
                frame, *_ = env.step(task.act(frame, plan, t))
                closest = min(closest, float(np.linalg.norm(env.unwrapped.get_xy() - end)))
            reached.append(closest <= radius)
            final.append(float(np.linalg.norm(env.unwrapped.get_xy() - end)))
    finally:
        env.close()
    return dict(segments=segments, horizon=horizon, reached=float(np.mean(reached)),
                final_distance_median=float(np.median(final)), final_distance_p90=float(np.percentile(final, 90)))
