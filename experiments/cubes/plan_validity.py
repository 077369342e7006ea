"""Where a cube planner's plans break the appendix's rules: sample plans per task and tally violations.

    python experiments/cubes/plan_validity.py cube-double [ROOT] [PLANS]

ROOT: the folder holding cube_cpu/<task>/ (default: the committed checkpoints/); PLANS per task and
guidance (default 10). Guidance: none (unguided), holistic (every cube pulled at once, scale 2) and
object-wise (cube i alone, scale 2, PLANS/n plans per cube), and those object-wise plans held
(`Task.object_plan`: the other cubes at their start, as MCTD's `hold_others`). Prints, per task and
guidance, how many plans break each rule, how many break none, how many of those reach every cube's
target ("reach") and how many bring their own cube to its target ("move"; held plans only).
"""
import sys
from collections import Counter

import numpy as np
import torch

from mctd.diffusion.sampling import sample_plans
from mctd.eval.cells import load_model_and_task
from mctd.planners.guidance import goal_guidance

torch.set_num_threads(1)
task_name = sys.argv[1]
root = sys.argv[2] if len(sys.argv) > 2 else None
plans = int(sys.argv[3]) if len(sys.argv) > 3 else 10
model, task = load_model_and_task("cube_cpu", task_name, checkpoints_root=root)
print(task_name, "checkpoint step", model.config.get("step"), "root", root or "checkpoints/")
env = task.make_env()
generator = torch.Generator().manual_seed(0)
for task_id in task.task_ids:
    obs, goal = task.reset(env, task_id, seed=0)
    start = torch.as_tensor(task.planned_state(obs), dtype=torch.float32)[None].expand(plans, -1)
    goal_t = torch.as_tensor(goal, dtype=torch.float32)[None]
    focus = torch.arange(plans) % task.n
    for name, guide, scale in (("none", None, 0.0),
                               ("holistic", goal_guidance(task, model, start[:1], goal_t), 2.0),
                               ("object-wise", goal_guidance(task, model, start[:1], goal_t, focus=focus), 2.0)):
        out = sample_plans(model, start, guide, scale, generator=generator).numpy()
        variants = [(name, out)]
        if name == "object-wise":
            variants.append(("held", [task.object_plan(p, start[0].numpy(), int(f)) for p, f in zip(out, focus)]))
        for label, batch in variants:
            tally, valid, reach, move = Counter(), 0, 0, 0
            for plan, f in zip(batch, focus):
                broken = task.violations(plan, start[0].numpy())
                tally.update(broken)
                valid += not broken
                reach += (not broken) and task._all_at_goal(plan, goal) is not None
                move += label == "held" and task.object_goal_step(plan, start[0].numpy(), goal, int(f)) is not None
            print(f"task {task_id} {label:11s} valid {valid}/{plans} reach {reach} move {move} broken {dict(tally)}",
                  flush=True)
