"""Are the warps of one-pass latent plans off the frames' manifold? (issue 37)

One-pass plans of a maze's planner as `latent_plans.py` samples them (N per task at the tree's guidance
scales, seeded), read by the evaluator twice: as planned, and after each planned latent is projected onto
the VAE's manifold by decoding it to a frame and encoding that frame (z' = mu(decode(z)): frames only, as
the planner may). If projected plans warp far less, the planner's frames are off-manifold noise the
estimator misreads; if not, the plans really leap.

    python experiments/visual_maze/manifold_projection.py [N] [PRESET] [MAZE] [CHECKPOINTS_ROOT]
"""
import sys

import numpy as np
import torch

from latent_plans import one_pass_plans
from mctd.eval.cells import load_model_and_task
from mctd.planners.registry import default_params

N = int(sys.argv[1]) if len(sys.argv) > 1 else 10
PRESET = sys.argv[2] if len(sys.argv) > 2 else "cpu"
MAZE = sys.argv[3] if len(sys.argv) > 3 else "medium"
ROOT = sys.argv[4] if len(sys.argv) > 4 else None
model, task = load_model_and_task(PRESET, f"visual-pointmaze-{MAZE}", ROOT)
vae = task.models.vae
scales = default_params("mctd", task)["guidance_scales"]


def project(plan: np.ndarray) -> np.ndarray:
    with torch.no_grad():
        return vae.encode(vae.decode_frames(torch.as_tensor(plan, dtype=torch.float32)))[0].numpy()


counts = {"planned": [0, 0, []], "projected": [0, 0, []]}   # plans without a warp, reaching the goal, max steps
for _, _, start, goal, plans in one_pass_plans(model, task, N):
    for plan in plans:
        for name, p in (("planned", plan), ("projected", project(plan))):
            pos, origin = task.plan_positions(p, start)
            counts[name][0] += not task.warps(p, start)
            counts[name][1] += task.goal_step(p, start, goal) is not None
            counts[name][2].append(np.linalg.norm(np.diff(np.concatenate([origin[None], pos]), axis=0), axis=-1).max())
total = N * len(scales) * len(task.task_ids)
print(f"{PRESET} step {model.config['step']}: {total} one-pass plans on {MAZE} ({N} per task and scale, scales {scales})")
for name, (free, reach, steps) in counts.items():
    print(f"{name:9s}: {free} without a warp, {reach} goal-reaching without a warp, "
          f"largest step per plan median {np.median(steps):.1f} units (p10 {np.quantile(steps, 0.1):.1f})")
