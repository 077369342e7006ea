"""How often the visual task's warp check flags a real trajectory (issue 37: MCTD's searches exhaust).

Held-out navigate trajectories (the validation split, as the VAE encoded them) cut into 500-step
windows, one latent every 5 env steps (a plan's shape), are real motion: none warps in true
positions. The task's evaluator sees the estimator's positions of the latents; this counts the
windows it calls warping at each threshold, and the largest estimated step of each window.

    python experiments/visual_maze/false_warps.py medium [large]
"""
import sys

import numpy as np

from mctd.tasks.visual_data import load_or_encode
from mctd.tasks.visual_pointmaze import VisualPointMaze
from mctd.tasks.visual_pointmaze import running_median as median_track

STRIDE, FRAMES = 5, 100

for maze in sys.argv[1:] or ["medium"]:
    task = VisualPointMaze(maze)
    data = load_or_encode(maze, task.models.directory / "vae", split="val", encoding=task.models.encoding)
    z, xy = data["z"], data["positions"]                   # (episodes, steps, latent), (..., 2)
    wins_z, wins_xy = [], []
    for start in range(0, z.shape[1] - STRIDE * FRAMES, 250):
        idx = start + STRIDE * np.arange(FRAMES + 1)
        wins_z.append(z[:, idx]); wins_xy.append(xy[:, idx])
    wz, wxy = np.concatenate(wins_z), np.concatenate(wins_xy)
    est = task.estimate(wz.reshape(-1, wz.shape[-1])).reshape(*wz.shape[:2], 2)
    true_step = np.linalg.norm(np.diff(wxy, axis=1), axis=-1)
    est_step = np.linalg.norm(np.diff(est, axis=1), axis=-1)
    print(f"{maze}: {len(wz)} windows of {FRAMES} frames, {STRIDE} env steps apart")
    print(f"  true step: median {np.median(true_step):.2f}, p99 {np.percentile(true_step, 99):.2f}, max {true_step.max():.2f}")
    print(f"  estimated step: median {np.median(est_step):.2f}, p99 {np.percentile(est_step, 99):.2f}, max {est_step.max():.2f}")
    print(f"  single-step estimate error |est step - true step|: p95 {np.percentile(abs(est_step - true_step), 95):.2f}")
    for thr in (2.0, 2.5, 3.0, 4.0, 5.0):
        print(f"  threshold {thr}: windows warping true {np.mean((true_step > thr).any(1)) * 100:5.1f} %,"
              f" estimated {np.mean((est_step > thr).any(1)) * 100:5.1f} %")
    print(f"  task.warp_threshold = {task.warp_threshold}")

    # A running median over k planned frames (edges: the window shrinks) before differencing: an
    # estimator outlier is one frame, a plan's warp persists. Synthetic warps to check it still
    # sees them: each window's second half swapped for another window's (a jump of that size).
    def running_median(p, k):  # the task's: the start (frame 0) as estimated, the planned frames smoothed
        return np.stack([np.concatenate([w[:1], median_track(w[1:], k)]) for w in p])

    rng = np.random.default_rng(0)
    other = rng.permutation(len(wz))
    cut = FRAMES // 2
    spliced_xy = np.concatenate([wxy[:, :cut], wxy[other, cut:]], 1)
    spliced_est = np.concatenate([est[:, :cut], est[other, cut:]], 1)
    jump = np.linalg.norm(spliced_xy[:, cut] - spliced_xy[:, cut - 1], axis=-1)
    big = jump > 3.0
    print(f"  synthetic warps (true jump > 3.0): {big.sum()} of {len(big)} splices")
    for k in (1, 3, 5, 7):
        f, fs = running_median(est, k), running_median(spliced_est, k)
        err = np.linalg.norm(f - wxy, axis=-1)
        print(f"  median of {k}: error mean {err.mean():.2f} p95 {np.percentile(err, 95):.2f}")
        for thr in (2.0, 2.5, 3.0):
            flagged = (np.linalg.norm(np.diff(f, axis=1), axis=-1) > thr).any(1)
            caught = (np.linalg.norm(np.diff(fs, axis=1), axis=-1) > thr).any(1)
            print(f"    threshold {thr}: real windows flagged {flagged.mean() * 100:5.1f} %;"
                  f" synthetic warps caught {caught[big].mean() * 100:5.1f} %")
