"""The Diffusion-Forcing transformer denoiser (Chen et al. 2024; paper Appendix "Diffusion Forcing").

Each token (a stack of `frame_stack` planned states) is concatenated with a sinusoidal embedding of
its *own* noise level, mapped by an MLP to `d_model`, given a sinusoidal position embedding and run
through a non-causal post-norm transformer encoder; a linear head predicts the clean token (x0).
Paper sizes: d_model 128, 12 layers, 4 heads, feed-forward 512 (about 2.4 M parameters).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch
from torch import nn


@dataclass
class DenoiserConfig:
    token_dim: int              # frame_stack * state_dim
    architecture: str = "transformer"
    d_model: int = 128          # paper: 128
    layers: int = 12            # paper: 12
    heads: int = 4              # paper: 4
    feedforward: int = 512      # paper: 512
    level_embed_dim: int = 64   # sinusoidal noise-level embedding (release: 64)
    max_tokens: int = 512       # longest sequence the position embedding covers
    dropout: float = 0.0        # paper: 0

    def to_dict(self):
        return asdict(self)


def sinusoidal(x: torch.Tensor, dim: int, max_period: float = 10000.0) -> torch.Tensor:
    """Standard transformer sinusoidal embedding of (any-shaped) scalars -> (..., dim)."""
    half = dim // 2
    freqs = torch.exp(-math.log(max_period) * torch.arange(half, dtype=torch.float32, device=x.device) / half)
    angles = x.float()[..., None] * freqs
    return torch.cat([torch.sin(angles), torch.cos(angles)], dim=-1)


class DFTransformer(nn.Module):
    """x0-predicting denoiser over token sequences with per-token noise levels."""

    def __init__(self, cfg: DenoiserConfig):
        super().__init__()
        self.cfg = cfg
        self.embed = nn.Sequential(nn.Linear(cfg.token_dim + cfg.level_embed_dim, cfg.d_model), nn.ReLU(),
                                   nn.Linear(cfg.d_model, cfg.d_model))
        layer = nn.TransformerEncoderLayer(cfg.d_model, cfg.heads, cfg.feedforward, cfg.dropout,
                                           activation="relu", batch_first=True, norm_first=False)
        self.encoder = nn.TransformerEncoder(layer, cfg.layers, enable_nested_tensor=False)
        self.head = nn.Linear(cfg.d_model, cfg.token_dim)
        self.register_buffer("positions", sinusoidal(torch.arange(cfg.max_tokens), cfg.d_model), persistent=False)

    def forward(self, x: torch.Tensor, step: torch.Tensor) -> torch.Tensor:
        """x: (B, T, token_dim) noisy tokens; step: (B, T) diffusion steps -> x0 estimate (B, T, token_dim)."""
        if x.shape[1] > self.cfg.max_tokens:
            raise ValueError(f"{x.shape[1]} tokens exceed max_tokens={self.cfg.max_tokens}")
        h = self.embed(torch.cat([x, sinusoidal(step, self.cfg.level_embed_dim)], dim=-1))
        h = h + self.positions[: x.shape[1]]
        return self.head(self.encoder(h))


def build_network(cfg: dict) -> nn.Module:
    """The denoiser network a checkpoint's `denoiser` config describes (transformer or U-Net)."""
    from mctd.diffusion.unet import TemporalUNet, UNetConfig
    from mctd.errors import choice

    arch = cfg.get("architecture", "transformer")
    if arch == "transformer":
        return DFTransformer(DenoiserConfig(**cfg))
    if arch == "unet":
        return TemporalUNet(UNetConfig(**cfg))
    raise choice("architecture", arch, ("transformer", "unet"))
