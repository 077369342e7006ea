"""Where the visual maze's one-pass latent plans go wrong (issue 37: MCTD exhausts its searches).

For each of the 5 medium tasks, `N` one-pass plans at each of the tree's guidance scales (seeded),
read as the task's evaluator reads them (estimated positions, running median): how many warp, where
the first warp is (frame, and whether at a token boundary), how many reach the goal before any warp,
and, to tell the planner from the evaluator, how many the *true* maze would call valid (the
positions through walls, with `PointMaze`'s geometry: evaluation only, never the planner's).

    python experiments/visual_maze/latent_plans.py [N] [PRESET] [MAZE] [CHECKPOINTS_ROOT]

MAZE: medium (default) or large. Each line also gives the median over plans of the track's closest
approach to the goal (estimated positions, env units; the goal radius is 2.0).
"""
import sys

import numpy as np
import torch

from mctd.diffusion.sampling import sample_plans
from mctd.eval.cells import load_model_and_task
from mctd.planners.guidance import goal_guidance
from mctd.planners.registry import default_params
from mctd.tasks import get_task


def one_pass_plans(model, task, n: int):
    """(task id, scale, start z, goal z, plans (n, frames, latent)) for each of the task's 5 tasks (seed 0)
    at each of the tree's guidance scales: one-pass plans sampled as Diffusion Forcing samples them, seeded."""
    env = task.make_env()
    for task_id in task.task_ids:
        frame, goal = task.reset(env, task_id, seed=0)
        start = task.encode(frame)
        s = torch.tensor(np.repeat(start[None], n, 0), dtype=torch.float32)
        g = torch.tensor(np.repeat(goal[None], n, 0), dtype=torch.float32)
        for scale in default_params("mctd", task)["guidance_scales"]:
            guide = goal_guidance(task, model, s, g) if scale else None
            plans = sample_plans(model, s, guide, scale, model.native_schedule,
                                 generator=torch.Generator().manual_seed(0)).cpu().numpy()
            yield task_id, scale, start, goal, plans
    env.close()


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    preset = sys.argv[2] if len(sys.argv) > 2 else "cpu"
    maze = sys.argv[3] if len(sys.argv) > 3 else "medium"
    model, task = load_model_and_task(preset, f"visual-pointmaze-{maze}", sys.argv[4] if len(sys.argv) > 4 else None)
    point = get_task(f"pointmaze-{maze}", frame_stride=model.frame_stride)
    scales = default_params("mctd", task)["guidance_scales"]
    totals = [0, 0, 0]   # plans, plans without a warp, plans reaching the goal before one
    print(f"{maze}, {preset} step {model.config['step']}: {n} plans per task and scale; evaluator: warp {task.warp_threshold}, "
          f"median of {task.warp_smoothing}; token = {model.frame_stack} frames; scales {scales}")
    for task_id, scale, start, goal, plans in one_pass_plans(model, task, n):
        true_start = point.task_start_goal(task_id)[0]
        warp_at, reach, wall_free, max_step, closest = [], 0, 0, [], []
        for plan in plans:
            pos, origin = task.plan_positions(plan, start)
            steps = np.linalg.norm(np.diff(np.concatenate([origin[None], pos]), axis=0), axis=-1)
            max_step.append(steps.max())
            closest.append(np.linalg.norm(pos - task.estimate(goal), axis=-1).min())
            over = np.nonzero(steps > task.warp_threshold)[0]
            warp_at.append(int(over[0]) if len(over) else None)
            reach += task.goal_step(plan, start, goal) is not None
            wall_free += point.geometry.wall_touch(np.concatenate([true_start[None, :2], pos])) is None
        warped = [w for w in warp_at if w is not None]
        boundary = sum(w % model.frame_stack == 0 for w in warped)
        print(f"task {task_id} scale {scale:4}: warp {len(warped):2}/{n} (first at frames {sorted(warped)[:6]}, "
              f"{boundary} at a token boundary), max step median {np.median(max_step):5.1f}; "
              f"reach goal before a warp {reach}/{n}; estimated track wall-free {wall_free}/{n}; "
              f"closest to the goal {np.median(closest):4.1f}")
        totals = [t + v for t, v in zip(totals, (n, n - len(warped), reach))]
    print(f"all: {totals[1]} of {totals[0]} plans without a warp, {totals[2]} reach the goal before one")


if __name__ == "__main__":
    main()
