"""Frames <-> tokens (Diffusion Forcing frame stacking; release: 10 frames per token).

A plan of F frames of state_dim D becomes F / frame_stack tokens of frame_stack * D values. Token 0
is a *context* token: the start state repeated frame_stack times (release).
"""
from __future__ import annotations

import torch

from mctd.errors import ConfigError


def check_divisible(frames: int, frame_stack: int, what: str = "plan frames") -> int:
    if frames % frame_stack:
        raise ConfigError(f"{what} = {frames} is not a multiple of frame_stack = {frame_stack}")
    return frames // frame_stack


def to_tokens(frames: torch.Tensor, frame_stack: int) -> torch.Tensor:
    """(B, F, D) -> (B, F / frame_stack, frame_stack * D)."""
    b, f, d = frames.shape
    return frames.reshape(b, check_divisible(f, frame_stack) , frame_stack * d)


def to_frames(tokens: torch.Tensor, state_dim: int) -> torch.Tensor:
    """(B, T, frame_stack * D) -> (B, T * frame_stack, D)."""
    b, t, k = tokens.shape
    return tokens.reshape(b, t * (k // state_dim), state_dim)


def context_token(start: torch.Tensor, frame_stack: int) -> torch.Tensor:
    """(B, D) start state -> (B, 1, frame_stack * D): the start repeated frame_stack times."""
    return start[:, None, :].repeat(1, 1, frame_stack)
