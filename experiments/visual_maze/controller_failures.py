"""Where Table 3 medium's MCTD loses the episodes whose plan reached the goal (issue 37: 73 % of its
failures): the ball's true path beside the plan's estimated positions, frame by frame.

For each (task id, seed) given, plays Table 3's MCTD episode as the sweep does and prints, every
planned frame (5 env steps), the plan's estimated (x, y), the ball's true (x, y) (read off the env for
this printout only), the distance between them and how far along the plan the ball is (the plan frame
nearest to it). Tells a ball that lags behind its time-indexed target from one stuck on a wall.

    python experiments/visual_maze/controller_failures.py [PRESET] TASK_ID:SEED ...
"""
import sys

import numpy as np

from mctd.eval.cells import load_model_and_task
from mctd.eval.episodes import run_episode
from mctd.planners.registry import build_planner
from mctd.sections.maze import RELEASE_MCTD


class TruePositions:
    """The task's env, keeping the ball's true (x, y) after every reset and step (printout only)."""

    def __init__(self, env):
        self.env, self.xy = env, []

    def __getattr__(self, name):
        return getattr(self.env, name)

    def reset(self, **kwargs):
        out = self.env.reset(**kwargs)
        self.xy = [self.env.unwrapped.get_xy().copy()]
        return out

    def step(self, action):
        out = self.env.step(action)
        self.xy.append(self.env.unwrapped.get_xy().copy())
        return out


def main() -> None:
    args = sys.argv[1:]
    preset = args.pop(0) if args and ":" not in args[0] else "cpu"
    model, task = load_model_and_task(preset, "visual-pointmaze-medium")
    planner, horizon, _ = build_planner("mctd", model, task, RELEASE_MCTD)
    for pair in args or ["3:0"]:
        task_id, seed = map(int, pair.split(":"))
        env = TruePositions(task.make_env())
        rec = run_episode(task, planner, task_id, seed, horizon, env=env, keep_trajectory=True)
        plan = task.estimate(rec["plans"][-1]["plan"])
        true = np.array(env.xy)[::task.frame_stride]
        goal = task.estimate(rec["goal"])
        print(f"task {task_id} seed {seed}: success {rec['success']:.0f}, steps {rec['steps']}, replans "
              f"{rec['replans']}, last plan value {rec['last_plan_value']}, plan frames {len(plan)}, "
              f"estimated goal {np.round(goal, 2)}, true goal {np.round(env.unwrapped.cur_goal_xy, 2)}")
        print(" frame   plan (x, y)     ball (x, y)    gap   nearest plan frame")
        for k in range(0, max(len(plan), len(true)), 2):
            p = plan[min(k, len(plan) - 1)]
            b = true[min(k, len(true) - 1)]
            nearest = int(np.argmin(np.linalg.norm(plan - b, axis=1)))
            print(f"{k:6d}  ({p[0]:5.2f}, {p[1]:5.2f})  ({b[0]:5.2f}, {b[1]:5.2f})  {np.linalg.norm(p - b):5.2f}  {nearest:4d}")
        env.close()


if __name__ == "__main__":
    main()
