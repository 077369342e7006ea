"""Does the planner's one-pass plan move like the data it learnt? (issue 37, large's U-Net)

From the starts of `N` training episodes (their first latent), one unguided one-pass plan each, seeded,
read through the position estimator: the step between planned frames (5 env steps) against the
same episodes' own stride-5 steps, median and largest, and the plans' first step (from the start).
A planner that learnt the data moves like it; one that did not leaps.

    python experiments/visual_maze/plan_steps.py MAZE [PRESET] [CHECKPOINTS_ROOT] [N]
"""
import sys

import numpy as np
import torch

from mctd.diffusion.sampling import sample_plans
from mctd.eval.cells import load_model_and_task
from mctd.tasks import visual_data
from mctd.visual.models import maze_dir


def steps(positions: np.ndarray) -> np.ndarray:
    """Distances between consecutive positions (..., T, 2) -> (..., T - 1)."""
    return np.linalg.norm(np.diff(positions, axis=-2), axis=-1)


def main() -> None:
    maze = sys.argv[1]
    preset = sys.argv[2] if len(sys.argv) > 2 else "cpu"
    root = sys.argv[3] if len(sys.argv) > 3 and sys.argv[3] != "-" else None
    n = int(sys.argv[4]) if len(sys.argv) > 4 else 20
    torch.set_num_threads(1)
    model, task = load_model_and_task(preset, f"visual-pointmaze-{maze}", root)
    z = visual_data.load_or_encode(maze, maze_dir(maze, task.models_root) / "vae", "train", 0, None, False, None,
                                   task.models.encoding)["z"][:n, ::model.frame_stride][:, :model.plan_frames + 1]
    data = steps(task.estimate(z))
    plans = sample_plans(model, torch.tensor(z[:, 0]), None, 0.0, model.native_schedule,
                         generator=torch.Generator().manual_seed(0)).numpy()
    planned = steps(task.estimate(np.concatenate([z[:, :1], plans], 1)))
    print(f"{maze}, {preset} step {model.config['step']}: {n} episodes' starts, one unguided plan each "
          f"({model.plan_frames} frames, {model.frame_stride} env steps apart), estimated positions")
    for name, s in (("data ", data), ("plans", planned)):
        print(f"  {name}: step median {np.median(s):.2f}, 95th pct {np.percentile(s, 95):.2f}, largest {s.max():.2f}; "
              f"first step median {np.median(s[:, 0]):.2f}, largest {s[:, 0].max():.2f}; "
              f"plans with a step > 2.5 (the evaluator's warp): {int((s > 2.5).any(1).sum())}/{n}")


if __name__ == "__main__":
    main()
