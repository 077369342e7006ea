"""The Diffusion-Forcing transformer denoiser (Chen et al. 2024; paper Appendix "Diffusion Forcing").

Each token (a stack of `frame_stack` planned states) is concatenated with a sinusoidal embedding of
its *own* noise level, mapped by an MLP to `d_model`, given a sinusoidal position embedding and run
through a non-causal post-norm transformer encoder; a linear head predicts the clean token (x0).
Paper sizes: d_model 128, 12 layers, 4 heads, feed-forward 512 (about 2.4 M parameters).
"""
from __future__ import annotations

import torch
from torch import nn

from mctd.denoiser_config import DenoiserConfig
from mctd.diffusion.embeddings import sinusoidal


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
