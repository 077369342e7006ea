"""Where a cube planner's plans jump: per-frame cube steps at token seams against inside tokens.

    python experiments/cubes/token_seams.py cube-double [PLANS]

A token holds `frame_stack` frames; a seam is the step from one token's last frame to the next
token's first. Prints the mean largest-cube step at seams and inside tokens for play-data windows
and for unguided plans from the same starts, and how many rule-breaking steps of those plans
(two cubes moving, a warp) fall on seams.
"""
import sys

import numpy as np
import torch

from mctd.diffusion.sampling import sample_plans
from mctd.eval.cells import load_model_and_task
from mctd.tasks.cube_data import plan_dataset

torch.set_num_threads(1)
task_name = sys.argv[1]
plans = int(sys.argv[2]) if len(sys.argv) > 2 else 32
model, task = load_model_and_task("cube_cpu", task_name)
windows = plan_dataset(task, size="cpu", progress=False).sample(np.random.default_rng(1), plans)
sampled = sample_plans(model, torch.as_tensor(windows[:, 0], dtype=torch.float32), None, 0.0,
                       generator=torch.Generator().manual_seed(0)).numpy()
print(task_name, "checkpoint step", model.config["step"], "frames per token", model.frame_stack)
for name, frames in (("data", windows), ("plans", np.concatenate([windows[:, :1], sampled], axis=1))):
    steps = np.linalg.norm(np.diff(task.positions(frames), axis=1), axis=-1)    # (B, T, n)
    seam = np.arange(steps.shape[1]) % model.frame_stack == 0
    largest = steps.max(-1)
    both = (steps > task.moving_step).sum(-1) > 1
    warp = largest > task.warp_threshold
    print(f"{name:5s} mean step at seams {largest[:, seam].mean():.2f} inside tokens {largest[:, ~seam].mean():.2f}; "
          f"two cubes moving: {both[:, seam].sum()} at seams / {both.sum()}; warps: {warp[:, seam].sum()} at seams "
          f"/ {warp.sum()}")
