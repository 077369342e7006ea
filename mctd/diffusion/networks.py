"""Builds a denoiser network from its config: the one place that knows every architecture."""
from __future__ import annotations

from torch import nn

from mctd.denoiser_config import denoiser_config
from mctd.diffusion.transformer import DFTransformer
from mctd.diffusion.unet import TemporalUNet

NETWORKS = {"transformer": DFTransformer, "unet": TemporalUNet}  # keyed like denoiser_config.ARCHITECTURES


def build_network(cfg: dict) -> nn.Module:
    """The denoiser network a checkpoint's (or preset's) `denoiser` config dict describes."""
    config = denoiser_config(cfg)
    return NETWORKS[config.architecture](config)
