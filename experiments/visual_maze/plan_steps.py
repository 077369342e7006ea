"""Does the planner's one-pass plan move like the data it learnt? (issue 37, large's U-Net)

`mctd.visual.plan_steps.plan_step_report` on the first `N` *training* episodes (the data the model
learnt; notebook 03's `planners_section` measures held-out ones): one unguided one-pass plan from each
episode's start, seeded, against the episodes' own steps, in estimated positions.

    python experiments/visual_maze/plan_steps.py MAZE [PRESET] [CHECKPOINTS_ROOT or -] [N]
"""
import sys

import torch

from mctd.eval.cells import load_model_and_task
from mctd.tasks import visual_data
from mctd.visual.models import maze_dir
from mctd.visual.plan_steps import plan_step_report


def main() -> None:
    maze = sys.argv[1]
    preset = sys.argv[2] if len(sys.argv) > 2 else "cpu"
    root = sys.argv[3] if len(sys.argv) > 3 and sys.argv[3] != "-" else None
    n = int(sys.argv[4]) if len(sys.argv) > 4 else 20
    torch.set_num_threads(1)
    model, task = load_model_and_task(preset, f"visual-pointmaze-{maze}", root)
    z = visual_data.load_or_encode(maze, maze_dir(maze, task.models_root) / "vae", "train", 0, None, False, None,
                                   task.models.encoding)["z"][:n]
    report = plan_step_report(model, task, z)
    print(f"{maze}, {preset} step {model.config['step']}: {n} training episodes' starts, one unguided plan each "
          f"({model.plan_frames} frames, {model.frame_stride} env steps apart), estimated positions")
    for name, s in report.items():
        print(f"  {name:5s}: step median {s['step_median']:.2f}, 95th pct {s['step_p95']:.2f}, largest "
              f"{s['step_largest']:.2f}; first step median {s['first_step_median']:.2f}; with a step > "
              f"{task.warp_threshold} (the evaluator's warp): {round(s['warping'] * n)}/{n}")


if __name__ == "__main__":
    main()
