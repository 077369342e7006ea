"""What the visual point maze reads off the VAE's latents (paper appendix "Visual Pointmaze"):

- `PositionEstimator`: z -> (x, y), trained on true positions with the VAE frozen; the guidance and
  the plan evaluator score its estimates of a latent plan's positions.
- `InverseDynamics`: a_t = f(z_{t-1}, z_t, z_{t+1}) (z_{-1} = z_0), the performer that follows a
  latent plan. A plan whose frames are `stride` env steps apart gives the pair (z_t, z_{t+stride});
  it is trained on latents `stride` steps apart, and its action is held for the stride's steps.

Both are MLPs fitted by `fit` (mean squared error, Adam; seconds to minutes on a CPU).
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn


def _mlp(inputs: int, hidden: tuple[int, ...], outputs: int) -> nn.Sequential:
    sizes = [inputs, *hidden]
    layers = [m for a, b in zip(sizes[:-1], sizes[1:]) for m in (nn.Linear(a, b), nn.GELU())]
    return nn.Sequential(*layers, nn.Linear(sizes[-1], outputs))


class Standardised(nn.Module):
    """An MLP on standardised inputs predicting standardised targets; statistics are buffers set
    from the training data by `fit`, so the module maps raw inputs to raw targets."""

    def __init__(self, inputs: int, outputs: int, hidden: tuple[int, ...] = (256, 256)):
        super().__init__()
        self.net = _mlp(inputs, hidden, outputs)
        for name, size in (("x_mean", inputs), ("x_std", inputs), ("y_mean", outputs), ("y_std", outputs)):
            self.register_buffer(name, torch.zeros(size) if name.endswith("mean") else torch.ones(size))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net((x - self.x_mean) / self.x_std) * self.y_std + self.y_mean


class PositionEstimator(Standardised):
    """z (B, latent) -> (x, y) (B, 2) in world units."""

    def __init__(self, latent: int = 8, hidden: tuple[int, ...] = (256, 256)):
        super().__init__(latent, 2, hidden)


class InverseDynamics(Standardised):
    """(z_{t-1}, z_t, z_{t+1}) (B, 3 latent) -> the action a_t (B, action_dim), clipped to [-1, 1]
    when acting (`act`)."""

    def __init__(self, latent: int = 8, action_dim: int = 2, hidden: tuple[int, ...] = (256, 256)):
        super().__init__(3 * latent, action_dim, hidden)

    @staticmethod
    def triples(z: np.ndarray, stride: int = 1) -> np.ndarray:
        """Inputs (T, 3 latent) along one trajectory's latents (T, latent): (z_{t-s}, z_t, z_{t+s})
        for t with t + s < T, z_{t-s} = z_0 where t < s (the paper's z_{-1} = z_0)."""
        t = np.arange(len(z) - stride)
        return np.concatenate([z[np.maximum(t - stride, 0)], z[t], z[t + stride]], axis=-1)

    def act(self, previous, current, following) -> np.ndarray:
        x = torch.as_tensor(np.concatenate([previous, current, following])[None], dtype=torch.float32)
        with torch.no_grad():
            return self(x)[0].clamp(-1, 1).numpy().astype(np.float64)


def fit(model: Standardised, x: np.ndarray, y: np.ndarray, steps: int = 20_000, batch_size: int = 256,
        lr: float = 1e-3, seed: int = 0) -> list[float]:
    """Fit `model` to map x -> y (numpy, float) by MSE on standardised values; returns the loss
    every 100 steps. Sets the model's standardisation from (x, y)."""
    g = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)
    x, y = torch.as_tensor(x, dtype=torch.float32), torch.as_tensor(y, dtype=torch.float32)
    with torch.no_grad():
        model.x_mean.copy_(x.mean(0)), model.x_std.copy_(x.std(0).clamp_min(1e-6))
        model.y_mean.copy_(y.mean(0)), model.y_std.copy_(y.std(0).clamp_min(1e-6))
    opt = torch.optim.Adam(model.net.parameters(), lr=lr)
    target = (y - model.y_mean) / model.y_std
    losses = []
    for step in range(steps):
        idx = torch.randint(len(x), (batch_size,), generator=g)
        loss = ((model.net((x[idx] - model.x_mean) / model.x_std) - target[idx]) ** 2).mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        if step % 100 == 0:
            losses.append(loss.item())
    return losses
