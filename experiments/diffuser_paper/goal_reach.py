"""Do guided one-pass plans of a Diffuser checkpoint come near the goal at all (warps ignored)?
(issue 42 probe). For each guidance scale: the fraction of plans with a frame within the goal
radius, the median closest approach to the goal, and the median distance of the last frame.

Usage: python experiments/diffuser_paper/goal_reach.py CHECKPOINT SAMPLING_STEPS(0: its own) SCALE...
"""
import sys

import numpy as np
import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.diffusion.sampling import sample_plans
from mctd.eval.sample_quality import sample_task_ids, starts_goals
from mctd.planners.guidance import goal_guidance
from mctd.tasks import get_task

torch.set_num_threads(1)
torch.set_flush_denormal(True)

model = PlanDenoiser.load(sys.argv[1])
steps = int(sys.argv[2])
sampler = model.with_sampling_steps(steps) if steps else model
task = get_task(model.config["task"], frame_stride=model.frame_stride)
start, goal = starts_goals(task, sample_task_ids(task, 20))
print(f"{sys.argv[1]}: {model.config['preset']} {model.config['task']} step {model.config['step']}, "
      f"{sampler.schedule.sampling_steps} steps, 20 plans (4 per task), goal radius {task.goal_radius}")
for scale in map(float, sys.argv[3:]):
    plans = sample_plans(sampler, start, goal_guidance(task, sampler, start, goal), scale, sampler.native_schedule,
                         eta=1.0, generator=torch.Generator().manual_seed(0)).numpy()
    dist = np.linalg.norm(plans - goal.numpy()[:, None], axis=-1)
    print(f"  scale {scale:g}: near the goal {float((dist.min(1) < task.goal_radius).mean()):.2f}, "
          f"closest {float(np.median(dist.min(1))):.2f}, last frame {float(np.median(dist[:, -1])):.2f}, "
          f"start jump {float(np.median(np.linalg.norm(plans[:, 0] - start.numpy(), axis=-1))):.2f}")
