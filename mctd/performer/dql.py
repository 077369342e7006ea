"""Diffusion-QL performer (Wang et al. 2023; paper Appendix "Value-Learning Policy"), reduced for CPUs.

Actor: a 5-step diffusion policy over actions (VP schedule, x0-prediction, MLP 3 x 256 Mish) given
the goal-conditioned state. Critics: an ensemble of Q networks (3 x 256 ReLU) trained by TD with
Polyak targets. Acting: draw `candidates` actions from the actor, keep the one the critics rank
highest by mean - `lcb` x std. As in the authors' later code the actor is trained by behaviour
cloning alone (their Q term is computed on detached actions, so it never reaches the actor); the
critics choose among its samples.
Deviations (named in the notebook): 2 critics instead of 64, fewer steps, 16 candidates picked by
the argmax of the bound instead of 50 drawn from its softmax.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch
from torch import nn


@dataclass
class DQLConfig:
    state_dim: int = 31            # performer input (goal_data.FEATURE_DIM)
    action_dim: int = 5
    hidden: int = 256              # width of the actor's and critics' 3 hidden layers (authors: 256)
    diffusion_steps: int = 5       # actor denoising steps (authors: 5)
    beta_min: float = 0.1          # VP schedule of the actor (authors' b_min, b_max)
    beta_max: float = 10.0
    critics: int = 2               # Q ensemble size (authors: 64)
    candidates: int = 16           # actions sampled per decision (authors: 50)
    lcb: float = 4.0               # the ranking bound mean - lcb x std over critics (authors: 4)

    def to_dict(self) -> dict:
        return asdict(self)


def _mlp(inp: int, hidden: int, out: int, act) -> nn.Sequential:
    return nn.Sequential(nn.Linear(inp, hidden), act(), nn.Linear(hidden, hidden), act(),
                         nn.Linear(hidden, hidden), act(), nn.Linear(hidden, out))


class DiffusionActor(nn.Module):
    """x0-predicting action denoiser eps(a_k, k, s) with a VP noise schedule."""

    def __init__(self, cfg: DQLConfig):
        super().__init__()
        self.cfg = cfg
        self.time = nn.Sequential(nn.Linear(16, 32), nn.Mish(), nn.Linear(32, 16))
        self.net = _mlp(cfg.action_dim + 16 + cfg.state_dim, cfg.hidden, cfg.action_dim, nn.Mish)
        k = cfg.diffusion_steps
        t = torch.arange(1, k + 1, dtype=torch.float64) / k
        # VP SDE discretised (Diffusion-QL): alpha_k = exp(-b_min/K - (b_max - b_min)(2k - 1)/(2K^2))
        alphas = torch.exp(-cfg.beta_min / k - 0.5 * (cfg.beta_max - cfg.beta_min) * (2 * t - 1 / k) / k)
        self.register_buffer("abar", torch.cumprod(alphas, 0).float())
        self.register_buffer("alphas", alphas.float())

    def _embed(self, k: torch.Tensor) -> torch.Tensor:
        half = 8
        freqs = torch.exp(-math.log(10000) * torch.arange(half, device=k.device) / (half - 1))
        arg = k.float()[:, None] * freqs[None]
        return self.time(torch.cat([arg.sin(), arg.cos()], dim=-1))

    def forward(self, noisy: torch.Tensor, k: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
        """Predicted clean action a_0."""
        return self.net(torch.cat([noisy, self._embed(k), state], dim=-1))

    def loss(self, action: torch.Tensor, state: torch.Tensor, generator=None) -> torch.Tensor:
        """Behaviour cloning: MSE of the x0 prediction at a random noise level."""
        b = action.shape[0]
        k = torch.randint(0, self.cfg.diffusion_steps, (b,), generator=generator)
        noise = torch.randn(action.shape, generator=generator)
        ab = self.abar[k][:, None]
        noisy = ab.sqrt() * action + (1 - ab).sqrt() * noise
        return ((self(noisy, k, state) - action) ** 2).mean()

    @torch.no_grad()
    def sample(self, state: torch.Tensor, generator=None) -> torch.Tensor:
        """DDPM ancestral sampling from noise, K steps; the action clamped to [-1, 1]."""
        a = torch.randn((state.shape[0], self.cfg.action_dim), generator=generator)
        for k in reversed(range(self.cfg.diffusion_steps)):
            kk = torch.full((state.shape[0],), k, dtype=torch.long)
            x0 = self(a, kk, state)
            if k == 0:
                a = x0
                break
            ab, ab_prev, alpha = self.abar[k], self.abar[k - 1], self.alphas[k]
            mean = (ab_prev.sqrt() * (1 - alpha) * x0 + alpha.sqrt() * (1 - ab_prev) * a) / (1 - ab)
            var = (1 - ab_prev) / (1 - ab) * (1 - alpha)
            a = mean + var.sqrt() * torch.randn(a.shape, generator=generator)
        return a.clamp(-1.0, 1.0)


class Critics(nn.Module):
    """An ensemble of Q(s, a) networks evaluated together: (B, critics)."""

    def __init__(self, cfg: DQLConfig):
        super().__init__()
        self.qs = nn.ModuleList(_mlp(cfg.state_dim + cfg.action_dim, cfg.hidden, 1, nn.ReLU) for _ in range(cfg.critics))

    def forward(self, state: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        x = torch.cat([state, action], dim=-1)
        return torch.cat([q(x) for q in self.qs], dim=-1)


class DQLPolicy(nn.Module):
    """Actor + critics; `act` is the performer's decision rule."""

    def __init__(self, cfg: DQLConfig):
        super().__init__()
        self.cfg = cfg
        self.actor, self.critics = DiffusionActor(cfg), Critics(cfg)

    @torch.no_grad()
    def act(self, state, generator=None) -> torch.Tensor:
        """(B, state_dim) -> (B, action_dim): the best of `candidates` actor samples by the critics' bound."""
        state = torch.as_tensor(state, dtype=torch.float32)
        single = state.ndim == 1
        state = state.reshape(-1, self.cfg.state_dim)
        b, c = state.shape[0], self.cfg.candidates
        rep = state.repeat_interleave(c, dim=0)
        actions = self.actor.sample(rep, generator)
        q = self.critics(rep, actions)
        score = (q.mean(-1) - self.cfg.lcb * q.std(-1, unbiased=False)).reshape(b, c)
        best = actions.reshape(b, c, -1)[torch.arange(b), score.argmax(dim=1)]
        return best[0] if single else best
