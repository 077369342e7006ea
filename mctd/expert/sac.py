"""Soft actor-critic as OGBench trains its ant expert (its `impls/agents/sac.py` recipe, in torch).

A tanh-squashed Gaussian actor with a state-dependent std (log std clipped to [-5, 2], final layers
initialised at scale 0.01), an ensemble of two Q networks with min-Q targets, a learnt temperature
alpha (log-parametrised, starting at 1) driven to the target entropy -0.5 x dim(A), Polyak-averaged
target critics (tau), and one Adam over every parameter. The actor's loss sees the critics' current
values but moves only the actor (OGBench differentiates each loss in its own parameters).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch
import torch.nn.functional as F
from torch import nn

from mctd.errors import ConfigError, choice


@dataclass
class SACConfig:
    """OGBench's expert recipe (data_gen_scripts/commands.sh, `ant`; impls/agents/sac.py defaults)."""
    hidden: tuple[int, ...] = (256, 256)   # actor and each critic: GELU MLPs
    lr: float = 1e-4                       # one Adam for actor, critics and temperature
    batch_size: int = 256
    discount: float = 0.99
    tau: float = 0.005                     # target critics: tau x online + (1 - tau) x target
    target_entropy_multiplier: float = 0.5  # target entropy = -multiplier x action dim (ant: -4)
    train_steps: int = 400_000             # env steps, one update each once the replay holds seed_steps
    seed_steps: int = 10_000               # uniformly random actions first
    replay_size: int = 1_000_000
    resample_interval: int = 100           # env steps between new commanded directions
    episode_steps: int = 1000              # the env's time limit (online-ant-v0's)
    seed: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


def recipe_with(overrides: dict[str, str] | None = None) -> SACConfig:
    """SACConfig with `overrides` {field: value as text (YAML)}; an unknown field or a value of the
    wrong type is a ConfigError naming it and the valid fields."""
    import yaml

    fields = SACConfig.__dataclass_fields__
    values = {}
    for key, text in (overrides or {}).items():
        if key not in fields:
            raise choice("expert recipe field", key, fields)
        value, default = yaml.safe_load(text), getattr(SACConfig, key)
        if isinstance(default, tuple) and isinstance(value, list):
            value = tuple(value)
        if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if type(value) is not type(default):
            raise ConfigError(f"expert recipe field {key} must be a {type(default).__name__}, got {text!r}")
        values[key] = value
    return SACConfig(**values)


def _init(layer: nn.Linear, scale: float = 1.0) -> nn.Linear:
    """Variance scaling, fan_avg, uniform (Flax's default_init in OGBench), zero bias."""
    fan_in, fan_out = layer.in_features, layer.out_features
    bound = math.sqrt(3 * scale / ((fan_in + fan_out) / 2))
    nn.init.uniform_(layer.weight, -bound, bound)
    nn.init.zeros_(layer.bias)
    return layer


def mlp(sizes: list[int]) -> nn.Sequential:
    """Linear layers with GELU after each (Flax's `nn.gelu`, which is the tanh approximation)."""
    layers = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [_init(nn.Linear(a, b)), nn.GELU(approximate="tanh")]
    return nn.Sequential(*layers)


class Actor(nn.Module):
    def __init__(self, obs_dim: int, action_dim: int, hidden: tuple[int, ...]):
        super().__init__()
        self.body = mlp([obs_dim, *hidden])
        self.mean = _init(nn.Linear(hidden[-1], action_dim), 0.01)
        self.log_std = _init(nn.Linear(hidden[-1], action_dim), 0.01)

    def forward(self, obs: torch.Tensor, generator: torch.Generator | None = None, deterministic: bool = False):
        """(action in [-1, 1], its log-probability under the squashed Gaussian)."""
        h = self.body(obs)
        mean, log_std = self.mean(h), self.log_std(h).clamp(-5.0, 2.0)
        if deterministic:
            return torch.tanh(mean), None
        noise = torch.randn(mean.shape, generator=generator)
        u = mean + noise * log_std.exp()
        # log N(u) - log|d tanh(u)/du|, the latter as 2 (log 2 - u - softplus(-2u)) (stable)
        log_prob = (-0.5 * noise ** 2 - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
        log_prob = log_prob - (2 * (math.log(2) - u - F.softplus(-2 * u))).sum(-1)
        return torch.tanh(u), log_prob


class Critics(nn.Module):
    """An ensemble of Q(s, a) networks evaluated together: (ensemble, B)."""

    def __init__(self, obs_dim: int, action_dim: int, hidden: tuple[int, ...], ensemble: int = 2):
        super().__init__()
        self.nets = nn.ModuleList([nn.Sequential(mlp([obs_dim + action_dim, *hidden]), _init(nn.Linear(hidden[-1], 1)))
                                   for _ in range(ensemble)])

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        x = torch.cat([obs, action], dim=-1)
        return torch.stack([net(x)[..., 0] for net in self.nets])


class SAC(nn.Module):
    def __init__(self, obs_dim: int, action_dim: int, config: SACConfig):
        super().__init__()
        self.config = config
        self.actor = Actor(obs_dim, action_dim, config.hidden)
        self.critics = Critics(obs_dim, action_dim, config.hidden)
        self.target = Critics(obs_dim, action_dim, config.hidden)
        self.target.load_state_dict(self.critics.state_dict())
        self.target.requires_grad_(False)
        self.log_alpha = nn.Parameter(torch.zeros(()))
        self.target_entropy = -config.target_entropy_multiplier * action_dim
        self.optimizer = torch.optim.Adam([p for p in self.parameters() if p.requires_grad], lr=config.lr)

    @torch.no_grad()
    def act(self, obs, generator: torch.Generator | None = None, deterministic: bool = False):
        """One action (numpy in, numpy out), clipped to [-1, 1]."""
        a, _ = self.actor(torch.as_tensor(obs, dtype=torch.float32)[None], generator, deterministic)
        return a[0].clamp(-1, 1).numpy().astype("float64")

    def update(self, batch: dict[str, torch.Tensor], generator: torch.Generator | None = None) -> dict[str, float]:
        """One gradient step on critic + actor + temperature losses; then the target update."""
        c = self.config
        alpha = self.log_alpha.exp().detach()
        with torch.no_grad():
            next_a, next_logp = self.actor(batch["next_observations"], generator)
            next_q = self.target(batch["next_observations"], next_a).min(0).values
            target = batch["rewards"] + c.discount * batch["masks"] * (next_q - alpha * next_logp)
        q = self.critics(batch["observations"], batch["actions"])
        critic_loss = ((q - target) ** 2).mean()  # over both critics and the batch (OGBench)
        a, logp = self.actor(batch["observations"], generator)
        self.critics.requires_grad_(False)  # the actor's loss moves the actor only
        actor_loss = (alpha * logp - self.critics(batch["observations"], a).min(0).values).mean()
        self.critics.requires_grad_(True)
        entropy = -logp.detach().mean()
        alpha_loss = self.log_alpha.exp() * (entropy - self.target_entropy)
        self.optimizer.zero_grad(set_to_none=True)
        (critic_loss + actor_loss + alpha_loss).backward()
        self.optimizer.step()
        with torch.no_grad():
            torch._foreach_lerp_(list(self.target.parameters()), list(self.critics.parameters()), c.tau)
        return dict(critic_loss=critic_loss.item(), actor_loss=actor_loss.item(), alpha=alpha.item(),
                    entropy=entropy.item(), q_mean=q.detach().mean().item())
