"""Diffusion core: noise schedules and DDIM math, the Diffusion-Forcing transformer, training."""
