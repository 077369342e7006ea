"""Diffusion core: noise schedules and DDIM math, the denoiser networks (built by `networks`),
training on any task's `PlanDataset` (`data`). Knows no task, planner or evaluation."""
