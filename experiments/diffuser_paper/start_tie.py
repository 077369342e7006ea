"""How tightly a Diffuser checkpoint ties its plan's first frames to the start (issue 42 probe).

Two measurements, printed:
1. Unguided one-pass plans from the task starts (10, DDIM eta 1, SAMPLING_STEPS steps; 0: the
   checkpoint's own): the median distance from the start to planned frames 0, 1, 2, 5, 10, 20, 50,
   and the median step between consecutive frames.
2. The network's x0 prediction on 32 dataset windows noised to sampling index k (shared level, the
   clean start as context): the median error of its first frame against the true one, beside an
   interior frame's (the 10th) and the data's own first step.

Usage: python experiments/diffuser_paper/start_tie.py CHECKPOINT [SAMPLING_STEPS]
"""
import sys

import numpy as np
import torch

from mctd.diffusion.model import PlanDenoiser
from mctd.diffusion.sampling import sample_plans
from mctd.diffusion.tokens import to_tokens
from mctd.eval.sample_quality import sample_task_ids, starts_goals
from mctd.tasks import get_dataset, get_task

torch.set_num_threads(1)
torch.set_flush_denormal(True)


def plan_start(model: PlanDenoiser, steps: int) -> None:
    sampler = model.with_sampling_steps(steps) if steps else model
    task = get_task(model.config["task"], frame_stride=model.frame_stride)
    start, _ = starts_goals(task, sample_task_ids(task, 10))
    plans = sample_plans(sampler, start, None, 0.0, sampler.native_schedule, eta=1.0,
                         generator=torch.Generator().manual_seed(0)).numpy()
    dist = np.linalg.norm(plans - start.numpy()[:, None], axis=-1)
    frames = [0, 1, 2, 5, 10, 20, 50]
    print(f"unguided plans, {sampler.schedule.sampling_steps} steps: median distance from the start at frames",
          dict(zip(frames, np.round(np.median(dist[:, frames], 0).astype(float), 2).tolist())),
          "| median step", round(float(np.median(np.linalg.norm(np.diff(plans, axis=1), axis=-1))), 3))


def x0_start_error(model: PlanDenoiser) -> None:
    data = get_dataset(model.config["task"], frame_stride=model.frame_stride, progress=False)
    batch = torch.from_numpy(data.sample(np.random.default_rng(0), 32)).float()
    x0 = to_tokens(batch[:, 1:], model.frame_stack)
    context = batch[:, :1].repeat(1, 1, model.frame_stack)
    sched, K, std = model.schedule, model.schedule.sampling_steps, torch.as_tensor(data.std).float()

    def frames(v):  # real-unit offsets (the mean cancels in differences)
        return v.reshape(len(v), -1, model.state_dim) * std

    true, start = frames(x0), frames(batch[:, :1])
    print("x0 prediction on dataset windows: k, |first - true first|, |10th - true 10th|, data's first step")
    for k in sorted({max(1, round(K * f)) for f in (0.02, 0.1, 0.25, 0.5, 0.8, 1.0)}):
        index = torch.cat([torch.zeros(len(x0), 1, dtype=torch.long), torch.full(x0.shape[:2], k)], 1)
        abar = sched.alpha_bar(sched.step_of(index[:, 1:]))[..., None]
        noise = torch.randn(x0.shape, generator=torch.Generator().manual_seed(k))
        with torch.no_grad():
            pred = frames(model.predict_x0(torch.cat([context, abar.sqrt() * x0 + (1 - abar).sqrt() * noise], 1),
                                           index)[:, 1:])

        def err(i):
            return float((pred[:, i] - true[:, i]).norm(dim=-1).median())

        print(f"  k={k:3d}  {err(0):.2f}  {err(9):.2f}  {float((true[:, 0] - start[:, 0]).norm(dim=-1).median()):.2f}")


if __name__ == "__main__":
    model = PlanDenoiser.load(sys.argv[1])
    print(f"{sys.argv[1]}: {model.config['preset']} {model.config['task']} step {model.config['step']}")
    plan_start(model, int(sys.argv[2]) if len(sys.argv) > 2 else 0)
    x0_start_error(model)
