"""Where the denoiser's tensors live: training, sampling, guidance and the tree's batches.

CPU is the default. `--device` (CLI) and the notebooks' `device` parameter name another torch
device ("cuda", "cuda:1", "mps"); `use` makes it this process's planning and training device, and
`current` is what loaders read when none is passed. Random numbers are always drawn on the CPU
from the planners' seeded generators and then moved, so a seed names the same noise on every
device (results can still differ by floating-point rounding). Environments, renderers, the cube
performer and the visual maze's per-frame VAE stay on the CPU.
"""
from __future__ import annotations

import torch

from mctd.errors import ConfigError

DEVICE_KINDS = ("cpu", "cuda", "mps")   # torch device types the library runs on ("cuda:N" picks a GPU)
_current = torch.device("cpu")


def available() -> list[str]:
    """Device names usable on this machine (CUDA's by index)."""
    names = ["cpu"]
    if torch.cuda.is_available():
        names += ["cuda"] + [f"cuda:{i}" for i in range(torch.cuda.device_count())]
    if getattr(torch.backends, "mps", None) is not None and torch.backends.mps.is_available():
        names.append("mps")
    return names


def check_device(name) -> torch.device:
    """The torch device `name` names, if this machine has it; else a ConfigError naming the valid ones."""
    try:
        device = torch.device(name)
    except (RuntimeError, TypeError):
        raise ConfigError(f"unknown device {name!r}; valid choices: {', '.join(DEVICE_KINDS)} "
                          f"(cuda:N for GPU N); on this machine: {', '.join(available())}") from None
    if device.type not in DEVICE_KINDS:
        raise ConfigError(f"unknown device {name!r}; valid choices: {', '.join(DEVICE_KINDS)}")
    if device.type != "cpu" and str(device) not in available():
        raise ConfigError(f"device {name!r} is not available here; valid choices on this machine: "
                          f"{', '.join(available())}")
    return device


def use(name) -> torch.device:
    """Make `name` (checked) this process's device for models loaded or trained without one."""
    global _current
    _current = check_device(name)
    return _current


def current() -> torch.device:
    """This process's device (`use`; default CPU)."""
    return _current


def resolve(device=None) -> torch.device:
    """`device` checked, or this process's device when None."""
    return current() if device is None else check_device(device)
