"""A VAE from 64x64x3 frames to an 8-d latent (paper appendix "Visual Pointmaze"), reparameterised:
z = mu + sigma * eps is what everything downstream (planner, estimator, inverse dynamics) sees.

The ball is 2-4 pixels of 4096, so a plain pixel loss can reconstruct the maze and drop it; the
reconstruction loss weighs the pixels where a frame differs from the maze's empty background (the
renderer knows it) `ball_weight` times more.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn


@dataclass
class VAEConfig:
    latent: int = 8                            # paper: 8
    channels: tuple[int, ...] = (16, 32, 64, 128)  # stride-2 conv stages: 64 -> 32 -> 16 -> 8 -> 4 pixels
    ball_weight: float = 50.0                  # loss weight of pixels off the empty background (1 elsewhere)
    ball_threshold: float = 8.0                # |frame - background| (of 255, any channel) marking the ball
    beta: float = 1.0                          # weight of the KL term against the summed squared error

    def to_dict(self) -> dict:
        return asdict(self)


class FrameVAE(nn.Module):
    def __init__(self, config: VAEConfig):
        super().__init__()
        self.config = c = config
        chans = [3, *c.channels]
        enc = []
        for a, b in zip(chans[:-1], chans[1:]):
            enc += [nn.Conv2d(a, b, 4, stride=2, padding=1), nn.SiLU()]
        self.encoder = nn.Sequential(*enc, nn.Flatten())
        self.side = 64 // 2 ** len(c.channels)
        flat = c.channels[-1] * self.side ** 2
        self.to_stats = nn.Linear(flat, 2 * c.latent)
        self.from_latent = nn.Linear(c.latent, flat)
        dec = []
        for a, b in zip(chans[::-1][:-1], chans[::-1][1:]):
            dec += [nn.ConvTranspose2d(a, b, 4, stride=2, padding=1), nn.SiLU()]
        self.decoder = nn.Sequential(*dec[:-1], nn.Sigmoid())

    @staticmethod
    def pixels(frames: torch.Tensor) -> torch.Tensor:
        """uint8 (B, 64, 64, 3) -> float (B, 3, 64, 64) in [0, 1]."""
        return frames.permute(0, 3, 1, 2).float() / 255.0

    def encode(self, frames: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(mu, log variance), each (B, latent), of uint8 frames (B, 64, 64, 3)."""
        mu, logvar = self.to_stats(self.encoder(self.pixels(frames))).chunk(2, dim=-1)
        return mu, logvar.clamp(-12.0, 6.0)

    def sample(self, frames: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """z = mu + sigma * eps (the latent every downstream model is fed)."""
        mu, logvar = self.encode(frames)
        return mu + (0.5 * logvar).exp() * torch.randn(mu.shape, generator=generator)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        """Latents (B, latent) -> frames as floats (B, 3, 64, 64) in [0, 1]."""
        return self.decoder(self.from_latent(z).view(-1, self.config.channels[-1], self.side, self.side))

    def decode_frames(self, z: torch.Tensor) -> torch.Tensor:
        """Latents -> uint8 frames (B, 64, 64, 3)."""
        return (self.decode(z) * 255).round().clamp(0, 255).to(torch.uint8).permute(0, 2, 3, 1)

    def loss(self, frames: torch.Tensor, background: torch.Tensor, generator: torch.Generator | None = None):
        """(loss, reconstruction, KL), per frame means: the ball-weighted summed squared error of the
        reconstruction from a sampled z, plus beta x KL(q(z | frame) || N(0, I))."""
        c = self.config
        mu, logvar = self.encode(frames)
        z = mu + (0.5 * logvar).exp() * torch.randn(mu.shape, generator=generator)
        target = self.pixels(frames)
        ball = (frames.float() - background.float()).abs().amax(-1) > c.ball_threshold  # (B, 64, 64)
        weight = 1.0 + (c.ball_weight - 1.0) * ball[:, None].float()
        recon = (weight * (self.decode(z) - target) ** 2).sum((1, 2, 3)).mean()
        kl = 0.5 * (mu ** 2 + logvar.exp() - 1.0 - logvar).sum(-1).mean()
        return recon + c.beta * kl, recon, kl
