"""A trained plan denoiser: network + noise schedule + token layout + normalisation, in one object.

Planners talk to this (never to the raw network): it converts between real-unit plans and
normalised tokens, and predicts x0 for tokens at per-token sampling indices.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from mctd import devices
from mctd.config import ScheduleConfig
from mctd.diffusion import checkpoint
from mctd.diffusion.networks import build_network
from mctd.diffusion.schedule import NoiseSchedule
from mctd.diffusion.tokens import check_divisible, context_token, to_frames, to_tokens
from mctd.errors import ConfigError


@dataclass
class PlanDenoiser:
    net: torch.nn.Module
    schedule: NoiseSchedule
    frame_stack: int            # planned frames per token (release: 10)
    frame_stride: int           # env steps between planned frames (1 dense, 5 sparse)
    horizon: int                # env steps of a full plan
    mean: torch.Tensor          # (state_dim,) normalisation
    std: torch.Tensor
    stabilization_step: int = 10  # clean (context) tokens are labelled with this diffusion step (release)
    config: dict | None = None
    nfe: int = 0                # network evaluations so far (each batched call counts once per sample)

    @property
    def device(self) -> torch.device:
        return self.mean.device

    def to(self, device) -> "PlanDenoiser":
        """Move the network, schedule and normalisation to `device` (in place, as `Module.to`); returns self."""
        self.net, self.schedule = self.net.to(device), self.schedule.to(device)
        self.mean, self.std = self.mean.to(device), self.std.to(device)
        return self

    @property
    def state_dim(self) -> int:
        return int(self.mean.numel())

    @property
    def plan_frames(self) -> int:
        return self.horizon // self.frame_stride

    @property
    def plan_tokens(self) -> int:
        return check_divisible(self.plan_frames, self.frame_stack)

    def _schedule_value(self, key: str) -> int:
        """A planners' default from the checkpoint's schedule section; configs written before the
        key existed get ScheduleConfig's default (the release's / paper's value)."""
        default = next(f.default for f in dataclasses.fields(ScheduleConfig) if f.name == key)
        return int((self.config or {}).get("schedule", {}).get(key, default))

    @property
    def pyramid_slope(self) -> int:
        """The pyramid slope the model was trained for (planners' default; release: 1)."""
        return self._schedule_value("pyramid_slope")

    @property
    def partial_denoising_steps(self) -> int:
        """Schedule rows per MCTD expansion the model was trained for (tree planners' default; paper: 20)."""
        return self._schedule_value("partial_denoising_steps")

    @property
    def native_schedule(self) -> str:
        """The sampling schedule the model was trained for: "full_sequence" if every token shared
        one noise level in training (Diffuser), else "pyramid" (Diffusion Forcing)."""
        shared = (self.config or {}).get("train", {}).get("noise_levels") == "shared"
        return "full_sequence" if shared else "pyramid"

    def normalise(self, x):
        return (x - self.mean) / self.std

    def unnormalise(self, x):
        return x * self.std + self.mean

    def start_token(self, start: torch.Tensor) -> torch.Tensor:
        """Real-unit start states (B, D) -> normalised context tokens (B, 1, K), on the model's device."""
        return context_token(self.normalise(start.float().to(self.device)), self.frame_stack)

    def tokens_to_plan(self, tokens: torch.Tensor) -> torch.Tensor:
        """Normalised plan tokens (B, T, K) (no context) -> real-unit frames (B, T * stack, D)."""
        return self.unnormalise(to_frames(tokens, self.state_dim))

    def to_frames(self, tokens: torch.Tensor) -> torch.Tensor:
        """Normalised tokens (B, T, K) -> normalised frames (B, T * stack, D)."""
        return to_frames(tokens, self.state_dim)

    def plan_to_tokens(self, plan: torch.Tensor) -> torch.Tensor:
        return to_tokens(self.normalise(plan.float().to(self.device)), self.frame_stack)

    def predict_x0(self, tokens: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
        """x0 estimate for tokens (B, T, K) at sampling indices (B, T) (0 = clean, K = noise)."""
        step = self.schedule.step_of(index)
        label = torch.where(step < 0, torch.full_like(step, self.stabilization_step), step)
        self.nfe += tokens.shape[0]
        return self.net(tokens, label)

    def with_sampling_steps(self, sampling_steps: int) -> "PlanDenoiser":
        """The same network sampled with K = `sampling_steps` DDIM steps (x0 prediction makes any
        K <= the training timesteps valid; Diffuser's "more denoising steps" budget, Sec. 5.5)."""
        if not 1 <= int(sampling_steps) <= self.schedule.timesteps:
            raise ConfigError(f"sampling_steps must be in 1..{self.schedule.timesteps} (the training "
                              f"timesteps), got {sampling_steps!r}")
        sched = NoiseSchedule(self.schedule.kind, self.schedule.timesteps, int(sampling_steps)).to(self.device)
        return replace(self, schedule=sched, nfe=0)

    @classmethod
    def load(cls, directory: Path, device=None) -> "PlanDenoiser":
        """The checkpoint in `directory` on `device` (None: this process's, `mctd.devices.current`)."""
        cfg = dict(checkpoint.read_config(directory), weights_id=checkpoint.weights_id(directory))
        net = build_network(cfg["denoiser"])
        checkpoint.load_weights(directory, net)
        net.eval().requires_grad_(False)
        data, sched = cfg["data"], cfg["schedule"]
        return cls(net=net, schedule=NoiseSchedule(sched["beta_schedule"], sched["timesteps"], sched["sampling_steps"]),
                   frame_stack=data["frame_stack"], frame_stride=data["frame_stride"], horizon=data["horizon"],
                   mean=torch.tensor(np.array(cfg["normalisation"]["mean"]), dtype=torch.float32),
                   std=torch.tensor(np.array(cfg["normalisation"]["std"]), dtype=torch.float32),
                   stabilization_step=sched["stabilization_step"], config=cfg).to(devices.resolve(device))
