"""The denoiser networks' configurations: plain data (no torch), so presets can be checked
against them without building a network.

A checkpoint's config.json `denoiser` section is one of these as a dict; `architecture` names
the dataclass (and the network `mctd.diffusion.networks.build_network` builds from it).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

from mctd.errors import choice

NOISE_LEVELS = ("shared", "per_token")  # one level per sample (Diffuser) or per token (Diffusion Forcing)


@dataclass
class DenoiserConfig:
    """The Diffusion-Forcing transformer (`mctd.diffusion.transformer`)."""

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


@dataclass
class UNetConfig:
    """Diffuser's temporal U-Net (`mctd.diffusion.unet`)."""

    token_dim: int                                   # values per token (Diffuser: one state per token)
    architecture: str = "unet"
    channels: list[int] = field(default_factory=lambda: [32, 128, 256])  # per resolution level (paper)
    kernel_size: int = 5                             # paper: 5
    time_embed_dim: int = 32                         # sinusoidal step embedding width
    noise_levels: str = "shared"                     # "shared" (Diffuser) | "per_token" (Diffusion Forcing)
    full_resolution_skip: bool = False               # Diffuser drops the finest level's skip (False); True
                                                     # adds a residual block that reads it, so each frame's
                                                     # output sees its own input (and the start's) directly

    def __post_init__(self):
        if self.noise_levels not in NOISE_LEVELS:
            raise choice("denoiser.noise_levels", self.noise_levels, NOISE_LEVELS)

    def to_dict(self):
        return asdict(self)


ARCHITECTURES = {"transformer": DenoiserConfig, "unet": UNetConfig}


def config_class(architecture: str) -> type:
    """The config dataclass of `architecture` ("transformer" or "unet")."""
    if architecture not in ARCHITECTURES:
        raise choice("denoiser.architecture", architecture, ARCHITECTURES)
    return ARCHITECTURES[architecture]


def denoiser_config(cfg: dict):
    """A `denoiser` dict (preset or config.json) as its dataclass, defaults filled in."""
    return config_class(cfg.get("architecture", "transformer"))(**cfg)
