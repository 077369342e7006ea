"""A VAE from 64x64x3 frames to an 8-d latent (paper appendix "Visual Pointmaze"), reparameterised:
z = mu + sigma * eps is what everything downstream (planner, estimator, inverse dynamics) sees.

The ball is 2-4 pixels of 4096: what a VAE must encode, and what a plain one drops. Measured
(`experiments/visual_maze/vae_variants/`): every variant that encoded the frame itself stayed at
the "ghost" reconstruction (the ball smeared over its likely places, KL falling towards 0) for
thousands of steps; the encoder's features are dominated by the maze, the same in every frame.
Three things make the ball the signal, all from the empty maze the renderer knows:
- the encoder sees frame - empty maze (mean-image subtraction) and each pixel's coordinates;
- the decoder draws on the empty maze: out = sigmoid(logit(empty maze) + net(z));
- the reconstruction loss weighs pixels off the empty maze (the ball) `ball_weight` times more.
Training also warms the KL weight up from 0 (`training.VAETrainConfig.kl_warmup_steps`).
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
    coordinates: bool = True                   # the encoder also sees each pixel's (x, y) (CoordConv)
    background_input: bool = True              # the encoder sees frame - empty maze: what varies is the ball
    background_base: bool = True               # the decoder draws on the empty maze

    def to_dict(self) -> dict:
        return asdict(self)


class FrameVAE(nn.Module):
    def __init__(self, config: VAEConfig):
        super().__init__()
        self.config = c = config
        chans = [3, *c.channels]
        enc = []
        for a, b in zip([5 if c.coordinates else 3, *chans[1:-1]], chans[1:]):
            enc += [nn.Conv2d(a, b, 4, stride=2, padding=1), nn.SiLU()]
        self.encoder = nn.Sequential(*enc, nn.Flatten())
        self.side = 64 // 2 ** len(c.channels)
        flat = c.channels[-1] * self.side ** 2
        self.to_stats = nn.Linear(flat, 2 * c.latent)
        self.from_latent = nn.Linear(c.latent, flat)
        dec = []
        for a, b in zip(chans[::-1][:-1], chans[::-1][1:]):
            dec += [nn.ConvTranspose2d(a, b, 4, stride=2, padding=1), nn.SiLU()]
        self.decoder = nn.Sequential(*dec[:-1])
        grid = torch.linspace(-1.0, 1.0, 64)
        self.register_buffer("coords", torch.stack(torch.meshgrid(grid, grid, indexing="ij"))[None], persistent=False)
        # the empty maze in [0, 1] and its logit (1, 3, 64, 64), set by `set_background` before training
        self.register_buffer("background", torch.zeros(1, 3, 64, 64))
        self.register_buffer("background_logit", torch.zeros(1, 3, 64, 64))

    def set_background(self, background: torch.Tensor) -> None:
        """The maze without the ball, uint8 (64, 64, 3): subtracted from the encoder's input
        (`background_input`) and the decoder's base (`background_base`)."""
        p = self.pixels(torch.as_tensor(background)[None])
        if self.config.background_input:
            self.background.copy_(p)
        if self.config.background_base:
            p = p.clamp(1e-3, 1 - 1e-3)
            self.background_logit.copy_(torch.log(p / (1 - p)))

    @staticmethod
    def pixels(frames: torch.Tensor) -> torch.Tensor:
        """uint8 (B, 64, 64, 3) -> float (B, 3, 64, 64) in [0, 1]."""
        return frames.permute(0, 3, 1, 2).float() / 255.0

    def encode(self, frames: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(mu, log variance), each (B, latent), of uint8 frames (B, 64, 64, 3)."""
        x = self.pixels(frames) - self.background
        if self.config.coordinates:
            x = torch.cat([x, self.coords.expand(len(x), -1, -1, -1)], dim=1)
        mu, logvar = self.to_stats(self.encoder(x)).chunk(2, dim=-1)
        return mu, logvar.clamp(-12.0, 6.0)

    def sample(self, frames: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """z = mu + sigma * eps (the latent every downstream model is fed)."""
        mu, logvar = self.encode(frames)
        return mu + (0.5 * logvar).exp() * torch.randn(mu.shape, generator=generator)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        """Latents (B, latent) -> frames as floats (B, 3, 64, 64) in [0, 1]."""
        out = self.decoder(self.from_latent(z).view(-1, self.config.channels[-1], self.side, self.side))
        return torch.sigmoid(out + self.background_logit)

    def decode_frames(self, z: torch.Tensor) -> torch.Tensor:
        """Latents -> uint8 frames (B, 64, 64, 3)."""
        return (self.decode(z) * 255).round().clamp(0, 255).to(torch.uint8).permute(0, 2, 3, 1)

    def loss(self, frames: torch.Tensor, background: torch.Tensor, generator: torch.Generator | None = None,
             beta: float | None = None):
        """(loss, reconstruction, KL), per frame means: the ball-weighted summed squared error of the
        reconstruction from a sampled z, plus beta x KL(q(z | frame) || N(0, I)) (beta: the config's
        unless given, e.g. during the KL warm-up)."""
        c = self.config
        mu, logvar = self.encode(frames)
        z = mu + (0.5 * logvar).exp() * torch.randn(mu.shape, generator=generator)
        target = self.pixels(frames)
        ball = (frames.float() - background.float()).abs().amax(-1) > c.ball_threshold  # (B, 64, 64)
        weight = 1.0 + (c.ball_weight - 1.0) * ball[:, None].float()
        recon = (weight * (self.decode(z) - target) ** 2).sum((1, 2, 3)).mean()
        kl = 0.5 * (mu ** 2 + logvar.exp() - 1.0 - logvar).sum(-1).mean()
        return recon + (c.beta if beta is None else beta) * kl, recon, kl
