"""Noise schedules and DDIM updates with per-token noise levels (Diffusion Forcing; paper Sec. 2.1).

Two index spaces:
- diffusion step t in {-1, 0, ..., T-1}: -1 is clean (alpha_bar = 1); T = `timesteps` (1000).
- sampling index k in {0, ..., K}: K = `sampling_steps` (50) is pure noise, 0 is clean; k maps to
  t = round(linspace(-1, T-1, K+1)[k]) (release). DDIM may jump between any two indices
  (level skipping), which is what jumpy denoising (Sec. 3.3) uses.
"""
from __future__ import annotations

import math

import torch

from mctd.errors import choice

BETA_SCHEDULES = ("linear", "cosine")


def make_betas(kind: str, timesteps: int, beta_start: float = 1e-4, beta_end: float = 0.02) -> torch.Tensor:
    """Linear betas (DDPM; the release's 1e-4..0.02) or the cosine schedule (Nichol & Dhariwal)."""
    if kind == "linear":
        return torch.linspace(beta_start, beta_end, timesteps, dtype=torch.float64)
    if kind == "cosine":
        s = 0.008
        x = torch.linspace(0, timesteps, timesteps + 1, dtype=torch.float64)
        f = torch.cos(((x / timesteps) + s) / (1 + s) * math.pi / 2) ** 2
        abar = f / f[0]
        return (1 - abar[1:] / abar[:-1]).clamp(max=0.999)
    raise choice("beta schedule", kind, BETA_SCHEDULES)


class NoiseSchedule:
    """alpha_bar lookups and the DDIM transition x_{t} -> x_{s} for s < t, elementwise per token."""

    def __init__(self, kind: str = "linear", timesteps: int = 1000, sampling_steps: int = 50):
        self.kind, self.timesteps, self.sampling_steps = kind, int(timesteps), int(sampling_steps)
        betas = make_betas(kind, self.timesteps)
        abar = torch.cumprod(1 - betas, dim=0)
        # Index 0 holds step -1 (clean), so alpha_bar(t) = self._abar[t + 1].
        self._abar = torch.cat([torch.ones(1, dtype=torch.float64), abar]).float()
        self.index_to_step = torch.linspace(-1, self.timesteps - 1, self.sampling_steps + 1).round().long()

    def to(self, device) -> "NoiseSchedule":
        """This schedule with its lookup tables on `device` (in place; returns self)."""
        self._abar, self.index_to_step = self._abar.to(device), self.index_to_step.to(device)
        return self

    def alpha_bar(self, step: torch.Tensor) -> torch.Tensor:
        """alpha_bar at diffusion steps `step` (any shape; -1 = clean -> 1)."""
        return self._abar.to(step.device)[step.long() + 1]

    def step_of(self, index: torch.Tensor) -> torch.Tensor:
        """Diffusion step for sampling index `index` (0 clean .. K pure noise)."""
        return self.index_to_step.to(index.device)[index.long()]

    def snr(self, step: torch.Tensor) -> torch.Tensor:
        a = self.alpha_bar(step)
        return a / (1 - a).clamp(min=1e-12)

    def q_sample(self, x0: torch.Tensor, step: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        """Forward process: sqrt(abar) x0 + sqrt(1 - abar) eps; `step` broadcasts over the last dim."""
        a = self.alpha_bar(step)[..., None]
        return a.sqrt() * x0 + (1 - a).sqrt() * noise

    def eps_from_x0(self, x_t, x0, step):
        a = self.alpha_bar(step)[..., None]
        return (x_t - a.sqrt() * x0) / (1 - a).sqrt().clamp(min=1e-8)

    def x0_from_eps(self, x_t, eps, step):
        a = self.alpha_bar(step)[..., None]
        return (x_t - (1 - a).sqrt() * eps) / a.sqrt()

    def ddim_step(self, x_t, x0, eps, step_from, step_to, eta: float = 0.0, generator=None):
        """DDIM (Song et al. 2021, Eq. 12) from `step_from` to `step_to` per token.

        Tokens whose step does not change are returned unchanged; step_to = -1 returns x0.
        """
        a_t = self.alpha_bar(step_from)[..., None]
        a_s = self.alpha_bar(step_to)[..., None]
        sigma = eta * ((1 - a_s) / (1 - a_t).clamp(min=1e-12) * (1 - a_t / a_s)).clamp(min=0).sqrt()
        direction = (1 - a_s - sigma**2).clamp(min=0).sqrt() * eps
        x_s = a_s.sqrt() * x0 + direction
        if eta > 0:  # drawn on the CPU from the seeded generator on every device (`mctd.devices`)
            noise = torch.randn(x_t.shape, generator=generator, dtype=x_t.dtype).to(x_t.device)
            x_s = x_s + sigma * noise
        same = (step_from == step_to)[..., None]
        return torch.where(same, x_t, x_s)
