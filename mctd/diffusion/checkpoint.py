"""Checkpoints: `model.safetensors` (inference weights, EMA if used) + `config.json`.

The JSON holds everything planning needs without the dataset: model sizes, noise schedule, token
layout, normalisation statistics and the dataset recipe. Training state for resuming
(`train_state.pt`: raw weights, optimiser, RNG states) sits beside them.
"""
from __future__ import annotations

import json
from pathlib import Path

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file

from mctd.errors import ConfigError
from mctd.io import atomic_path, commit, write_json

CONFIG_KEYS = ("denoiser", "schedule", "data", "normalisation", "train", "step")
WEIGHT_DTYPES = {"float32": torch.float32, "float16": torch.float16}


def save(directory: Path, model: torch.nn.Module, config: dict) -> None:
    directory = Path(directory)
    _write_weights(directory, {k: v.detach().cpu() for k, v in model.state_dict().items()})
    write_json(directory / "config.json", config)


def _write_weights(directory: Path, state: dict[str, torch.Tensor]) -> None:
    tmp = atomic_path(directory / "model.safetensors")
    try:
        save_file({k: v.contiguous() for k, v in state.items()}, str(tmp))
        commit(tmp, directory / "model.safetensors")
    finally:
        tmp.unlink(missing_ok=True)


def weights_id(directory: Path) -> str:
    """The identity of a checkpoint's weights: the first 12 hex digits of model.safetensors' SHA-256
    (two models trained to the same step on other data or code differ here; episode keys hold it)."""
    import hashlib

    return hashlib.sha256((Path(directory) / "model.safetensors").read_bytes()).hexdigest()[:12]


def read_config(directory: Path, keys: tuple = CONFIG_KEYS) -> dict:
    path = Path(directory) / "config.json"
    if not path.exists():
        raise ConfigError(f"no checkpoint at {directory}: {path.name} is missing")
    try:
        config = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise ConfigError(f"checkpoint config {path} is truncated or corrupt ({e})") from None
    missing = [k for k in keys if k not in config]
    if missing:
        raise ConfigError(f"checkpoint config {path} lacks keys {missing}")
    return config


def read_weights(directory: Path) -> dict[str, torch.Tensor]:
    path = Path(directory) / "model.safetensors"
    if not path.exists():
        raise ConfigError(f"checkpoint {directory} has no model.safetensors")
    try:
        return load_file(str(path))
    except (SafetensorError, OSError, ValueError) as e:
        raise ConfigError(f"checkpoint weights {path} are truncated or corrupt ({e})") from None


def load_weights(directory: Path, model: torch.nn.Module) -> None:
    path = Path(directory) / "model.safetensors"
    state = read_weights(directory)
    try:
        model.load_state_dict(state)
    except RuntimeError as e:
        raise ConfigError(f"checkpoint weights {path} do not fit the model in config.json: {e}") from None


def convert_weights(directory: Path, dtype: str) -> int:
    """Rewrite the checkpoint's `model.safetensors` at `dtype` (atomically) and return its size in bytes.

    float16 halves what a committed checkpoint costs; the weights load into the float32 network as
    they are, so measure the converted checkpoint, which is the one shipped. `config.json` records
    the dtype as `weights_dtype`.
    """
    if dtype not in WEIGHT_DTYPES:
        raise ConfigError(f"unknown weights dtype {dtype!r}; choose one of {sorted(WEIGHT_DTYPES)}")
    directory = Path(directory)
    config = read_config(directory, keys=())   # any checkpoint: a denoiser's or the cube performer's
    _write_weights(directory, {k: v.to(WEIGHT_DTYPES[dtype]) for k, v in read_weights(directory).items()})
    write_json(directory / "config.json", dict(config, weights_dtype=dtype))
    return (directory / "model.safetensors").stat().st_size


def save_resume_state(path: Path, parts: dict, generator: torch.Generator, rng, step: int, elapsed: float,
                      config: dict) -> None:
    """Atomically write a training run's resume state: each of `parts` ({name: module or optimiser})
    by its state_dict, the torch generator's and numpy Generator's states, step, seconds, config."""
    tmp = atomic_path(Path(path))
    try:
        torch.save(dict({name: p.state_dict() for name, p in parts.items()}, torch_rng=generator.get_state(),
                        numpy_rng=rng.bit_generator.state, step=step, elapsed=elapsed, config=config), tmp)
        commit(tmp, Path(path))
    finally:
        tmp.unlink(missing_ok=True)


def load_resume_state(path: Path, parts: dict, generator: torch.Generator, rng, same: tuple, config: dict,
                      what: str) -> tuple[int, float]:
    """Restore what `save_resume_state` wrote into `parts` and the generators; (step, seconds).
    The saved config must equal `config` in the keys `same`, else a ConfigError (`what` names it)."""
    state = torch.load(path, weights_only=False)
    if any(state["config"][k] != config[k] for k in same):
        raise ConfigError(f"{path} was trained with another {what}; use a new directory")
    for name, p in parts.items():
        p.load_state_dict(state[name])
    generator.set_state(state["torch_rng"])
    rng.bit_generator.state = state["numpy_rng"]
    return state["step"], state["elapsed"]
