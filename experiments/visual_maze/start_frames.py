"""Does guidance's "stay at the start" span starve the replanning methods on sparse plans?

J pulls the first `start_frames` planned frames to the start (release: 10, one dense token = 10 env
steps). On our sparse plans (frame stride 5) 10 frames are 50 env steps: exactly what Diffusion
Forcing and MCTD-Replanning execute before they replan (open-loop horizon 50). This plays a method's
episodes at several `start_frames` (2 = the release's 10 env steps) and prints success and steps.

    python experiments/visual_maze/start_frames.py TASK METHOD SEEDS START_FRAMES...
    e.g. python experiments/visual_maze/start_frames.py visual-pointmaze-medium diffusion_forcing 0,1 10 2
"""
import sys
import time

import numpy as np

from mctd.eval.cells import load_model_and_task
from mctd.eval.episodes import run_episode
from mctd.planners.registry import build_planner, model_preset


def main() -> None:
    task_name, method, seeds, *spans = sys.argv[1:]
    model, task = load_model_and_task(model_preset(method, "cpu", task_name), task_name)  # Diffusers: the twin
    planner, horizon, _ = build_planner(method, model, task, {})
    env = task.make_env()
    for span in map(int, spans):
        task.start_frames = span
        outcomes = []
        for seed in map(int, seeds.split(",")):
            for task_id in task.task_ids:
                t0 = time.perf_counter()
                rec = run_episode(task, planner, task_id, seed, horizon, env=env)
                outcomes.append(rec["success"])
                print(f"{task_name} {method} start_frames {span} task {task_id} seed {seed}: success "
                      f"{rec['success']:.0f} steps {rec['steps']} replans {rec['replans']} "
                      f"({time.perf_counter() - t0:.0f} s)", flush=True)
        print(f"== start_frames {span}: {np.mean(outcomes):.0%} of {len(outcomes)} episodes", flush=True)
    env.close()


if __name__ == "__main__":
    main()
