"""Diffuser's temporal U-Net (Janner et al. 2022; paper Appendix, "Diffuser Hyperparameters").

1-D convolutions over the whole trajectory: residual blocks (kernel 5, GroupNorm, Mish) with a
diffusion-step embedding, downsampled between resolution levels; channels 32 / 128 / 256 (the
paper's setting). Sequences are padded to a multiple of the total downsampling factor and cropped
back. As in Diffuser, the finest level's skip is not read back unless `full_resolution_skip`.
Two ways to read the noise level (`noise_levels`, derived from `train.noise_levels`):
- "shared" (Diffuser): the whole sequence shares one level, read from the last token (the context
  token 0 is the inpainted start); one embedding per sample, added at every position.
- "per_token" (Diffusion Forcing on a convolutional backbone, our lever for token joining): every
  frame has its own level; its embedding is added at its own position, average-pooled to each
  coarser resolution, so the pyramid scheduling matrix applies unchanged (Sec. 3.2).
"""
from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from mctd.denoiser_config import UNetConfig
from mctd.diffusion.embeddings import sinusoidal


class Mish(nn.Module):
    """Mish, x tanh(softplus(x)), as x n / (n + 2) with n = e^x (e^x + 2): the same function in one
    exp and a few elementwise ops, in place where no gradient needs the intermediates; ~2x faster
    than `F.mish` on this CPU torch (issue 40; scripts/bench_speed.py). Above x = 20 the ratio is 1
    in float32, so e^x is clipped there."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        n = torch.exp(x.clamp(max=20.0))
        if torch.is_grad_enabled() and x.requires_grad:
            n = n * (n + 2)
            return x * n / (n + 2)
        n.mul_(n + 2)
        return n.div_(n + 2).mul_(x)


class ConvBlock(nn.Sequential):
    def __init__(self, c_in: int, c_out: int, k: int):
        super().__init__(nn.Conv1d(c_in, c_out, k, padding=k // 2), nn.GroupNorm(8, c_out), Mish())


class ResidualBlock(nn.Module):
    """Two conv blocks; the step embedding (B, e) or per position (B, L, e) is added after the
    first; 1x1 conv on the skip path."""

    def __init__(self, c_in: int, c_out: int, embed: int, k: int):
        super().__init__()
        self.first, self.second = ConvBlock(c_in, c_out, k), ConvBlock(c_out, c_out, k)
        self.time = nn.Sequential(Mish(), nn.Linear(embed, c_out))
        self.skip = nn.Conv1d(c_in, c_out, 1) if c_in != c_out else nn.Identity()

    def forward(self, x, t):
        emb = self.time(t)
        emb = emb.transpose(1, 2) if emb.dim() == 3 else emb[..., None]
        return self.second(self.first(x) + emb) + self.skip(x)


class TemporalUNet(nn.Module):
    def __init__(self, cfg: UNetConfig):
        super().__init__()
        self.cfg = cfg
        k, e = cfg.kernel_size, cfg.time_embed_dim
        self.time = nn.Sequential(nn.Linear(e, 4 * e), Mish(), nn.Linear(4 * e, e))
        dims = [cfg.token_dim, *cfg.channels]
        levels = list(zip(dims[:-1], dims[1:]))
        self.downs = nn.ModuleList()
        for i, (a, b) in enumerate(levels):
            last = i == len(levels) - 1
            self.downs.append(nn.ModuleList([ResidualBlock(a, b, e, k), ResidualBlock(b, b, e, k),
                                             nn.Conv1d(b, b, 3, 2, 1) if not last else nn.Identity()]))
        mid = dims[-1]
        self.mid = nn.ModuleList([ResidualBlock(mid, mid, e, k), ResidualBlock(mid, mid, e, k)])
        self.ups = nn.ModuleList()
        for a, b in reversed(levels[1:]):
            self.ups.append(nn.ModuleList([ResidualBlock(2 * b, a, e, k), ResidualBlock(a, a, e, k),
                                           nn.ConvTranspose1d(a, a, 4, 2, 1)]))
        c0 = cfg.channels[0]
        self.fine = ResidualBlock(2 * c0, c0, e, k) if cfg.full_resolution_skip else None
        self.final = nn.Sequential(ConvBlock(c0, c0, k), nn.Conv1d(c0, cfg.token_dim, 1))
        self.factor = 2 ** (len(levels) - 1)

    def forward(self, x: torch.Tensor, step: torch.Tensor) -> torch.Tensor:
        """x: (B, T, token_dim); step: (B, T) diffusion steps -> x0 (B, T, token_dim)."""
        n = x.shape[1]
        pad = (-n) % self.factor
        h = F.pad(x.transpose(1, 2), (0, pad), mode="replicate") if pad else x.transpose(1, 2)
        ts = self.level_embeddings(step, pad)
        skips = []
        for i, (res1, res2, down) in enumerate(self.downs):
            h = res2(res1(h, ts[i]), ts[i])
            skips.append(h)
            h = down(h)
        for block in self.mid:
            h = block(h, ts[-1])
        for i, (res1, res2, up) in enumerate(self.ups):
            t = ts[len(self.downs) - 1 - i]
            h = up(res2(res1(torch.cat([h, skips.pop()], dim=1), t), t))
        if self.fine is not None:  # the first level's skip, which Diffuser's layout leaves unused
            h = self.fine(torch.cat([h, skips.pop()], dim=1), ts[0])
        h = self.final(h)
        return h[:, :, :n].transpose(1, 2)

    def level_embeddings(self, step: torch.Tensor, pad: int) -> list[torch.Tensor]:
        """The step embedding at each resolution level, finest first: shared (B, e) for every
        level, or per position (B, L / 2^i, e), padded like the sequence and average-pooled."""
        e = self.cfg.time_embed_dim
        if self.cfg.noise_levels == "shared":
            return [self.time(sinusoidal(step[:, -1], e))] * len(self.downs)
        step = F.pad(step[:, None].float(), (0, pad), mode="replicate")[:, 0] if pad else step
        out = [self.time(sinusoidal(step, e)).transpose(1, 2)]
        for _ in range(len(self.downs) - 1):
            out.append(F.avg_pool1d(out[-1], 2))
        return [x.transpose(1, 2) for x in out]
