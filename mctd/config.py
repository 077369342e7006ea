"""Presets (params/presets/*.yaml, params/experiments/*.yaml) and typed parameter parsing.

A preset is found by name in params/presets/ (the canonical presets) first, then in
params/experiments/ (probes). It has five sections whose keys are the fields of the dataclasses
below (and `DenoiserConfig` / `UNetConfig`); every key is documented where its dataclass defines
it. A preset may name a `base:` preset (in either folder) and set only the keys it changes.

A preset may also carry `tasks: {<task>: <preset>}`: on that task it plans with the other preset's
checkpoint (`model_preset_for`). The mapping is not one of the sections and is *not* inherited
through `base:`: a variant of a preset is its own model, trained and checkpointed per task, so it
plans with its own checkpoints unless its own file maps a task.

Values given as strings (papermill passes strings) are parsed to the field's type; unknown keys,
sections or presets raise ConfigError naming the valid choices.
"""
from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from mctd.denoiser_config import NOISE_LEVELS, DenoiserConfig, config_class
from mctd.errors import ConfigError, choice

PARAMS_DIR = Path(__file__).resolve().parent.parent / "params"
PRESET_FOLDERS = ("presets", "experiments")  # under PARAMS_DIR, searched in this order
INIT_MODES = ("resume", "warm_start")


def _stems(folder: str) -> set[str]:
    return {path.stem for path in (PARAMS_DIR / folder).glob("*.yaml")}


def preset_names() -> tuple[str, ...]:
    """Every preset: the stems of params/{presets,experiments}/*.yaml (adding a preset is adding its file)."""
    return tuple(sorted(set().union(*map(_stems, PRESET_FOLDERS))))


def canonical_preset_names() -> tuple[str, ...]:
    """The canonical presets only: the stems of params/presets/*.yaml."""
    return tuple(sorted(_stems(PRESET_FOLDERS[0])))


def preset_path(name: str) -> Path:
    """The file of preset `name`: params/presets/ first, then params/experiments/."""
    for folder in PRESET_FOLDERS:
        if (path := PARAMS_DIR / folder / f"{name}.yaml").exists():
            return path
    raise choice("preset", name, preset_names())


def _read_file(name: str) -> dict:
    """The top-level mapping of preset `name`'s file, as written (base and tasks included)."""
    raw = yaml.safe_load(preset_path(name).read_text()) or {}
    if not isinstance(raw, dict):
        raise ConfigError(f"preset file {preset_path(name)} is not a mapping of sections")
    return raw


def preset_tasks(name: str) -> dict[str, str]:
    """The `tasks: {<task>: <preset>}` mapping of preset `name`'s own file ({} without one); every
    target must be a preset."""
    tasks = _read_file(name).get("tasks") or {}
    if not isinstance(tasks, dict):
        raise ConfigError(f"tasks of preset {name!r} must map task names to presets, got {tasks!r}")
    names = preset_names()
    for task, target in tasks.items():
        if target not in names:
            raise choice(f"preset in tasks.{task} of preset {name!r}:", target, names)
    return {str(k): str(v) for k, v in tasks.items()}


def model_preset_for(preset: str, task: str) -> str:
    """The preset whose checkpoint `preset` plans with on `task`: the target of its `tasks`
    mapping (followed on while the target maps the task too), else `preset` itself. A name with
    no preset file (e.g. a Diffuser twin never defined) has no mapping; a cycle is an error."""
    chain = [preset]
    while chain[-1] in preset_names():
        target = preset_tasks(chain[-1]).get(task)
        if target is None or target == chain[-1]:
            break
        if target in chain:
            raise ConfigError(f"tasks mappings of presets form a cycle on {task}: {' -> '.join(chain + [target])}")
        chain.append(target)
    return chain[-1]


@dataclass
class DataConfig:
    frame_stride: int = 1          # env steps between planned frames (release 1; Fast-MCTD sparse: 5)
    frame_stack: int = 10          # planned frames per token (release: 10)
    episodes: int | None = None    # dataset episodes (None: `size`'s); small preset shrinks it
    size: str = "paper"            # paper (OGBench's episode counts) or cpu (cubes: ours, cube_data.CUBES)
    dataset_seed: int = 0          # seed of the offline dataset generator


@dataclass
class ScheduleConfig:
    beta_schedule: str = "linear"  # release: linear 1e-4..0.02
    timesteps: int = 1000          # diffusion steps T
    sampling_steps: int = 50       # DDIM steps K (release: 50)
    stabilization_step: int = 10   # label of clean context tokens (paper: "stabilization level 10")
    pyramid_slope: int = 1         # level gap between adjacent tokens of the pyramid scheduling matrix:
                                   # the planners' default and the rows of pyramid-row training (release: 1)
    partial_denoising_steps: int = 20  # schedule rows one MCTD expansion denoises, the tree planners' default
                                       # (paper: 20); with the rows it sets the tree depth


@dataclass
class TrainConfig:
    steps: int = 200_000           # optimiser steps (paper: 200k)
    batch_size: int = 1024         # paper: 1024
    lr: float = 5e-4               # AdamW learning rate (paper: 5e-4)
    weight_decay: float = 1e-4     # paper: 1e-4
    warmup_steps: int = 10_000     # linear warm-up (paper: 10k)
    lr_decay: str = "constant"     # after warm-up: "constant" (release) or "cosine" (to 10% of lr)
    ema_decay: float = 0.0         # EMA of weights for inference (0 = off; release: off)
    noise_levels: str = "per_token"    # "per_token" (Diffusion Forcing) or "shared" (Diffuser: one level per
                                       # sample, the context token stays clean: start inpainting)
    loss_weighting: str = "min_snr"    # "min_snr" (release: min(SNR, snr_clip)) or "uniform" (Diffuser)
    pyramid_fraction: float = 0.0      # per_token only: fraction of samples whose levels are one random row of
                                       # the pyramid scheduling matrix (Sec. 3.1), the level pattern the
                                       # planners query; the rest draw independent levels (release: 0)
    context_noise_prob: float = 0.5    # prob. the context token draws a low noise level (release)
    context_max_step: int = 250        # ... uniform in [0, context_max_step) (release: 250)
    padding_weight: float = 0.05       # loss weight of tokens past the random cut point (release)
    snr_clip: float = 5.0              # min-SNR loss weight clip gamma (release: 5)
    init_from: str | None = None       # preset whose checkpoint of the same task starts this run (looked up in
                                       # the init root: `python -m mctd train --init-root`, default checkpoints/)
    init_mode: str = "resume"          # how init_from starts it: "resume" continues that run exactly from its
                                       # train_state.pt (weights, optimiser, EMA, RNG, step; an error if it has
                                       # none): training continued with new settings. "warm_start" takes only
                                       # its weights (model.safetensors) with a fresh optimiser; the step
                                       # count goes on from that checkpoint's step
    stop_at: dict[str, int] | None = None  # {task: step}: end that task's run (resumably) at this step instead of
                                       # `steps`, which still sets the learning-rate schedule: where a
                                       # committed run was stopped (time-boxed, or where it measured best)
    seed: int = 0                      # seeds model init, window sampling and noise
    threads: int = 2                   # torch CPU threads
    checkpoint_every: int = 1000       # steps between checkpoints (training resumes from the last)
    log_every: int = 100               # steps between loss log lines

    def last_step(self, task: str) -> int:
        """The step `task`'s run ends at: its `stop_at` if set, else `steps`."""
        return (self.stop_at or {}).get(task, self.steps)

    def __post_init__(self):
        for name, valid in (("noise_levels", NOISE_LEVELS), ("loss_weighting", ("min_snr", "uniform")),
                            ("lr_decay", ("constant", "cosine")), ("init_mode", INIT_MODES)):
            if getattr(self, name) not in valid:
                raise choice(f"train.{name}", getattr(self, name), valid)
        if self.init_from is not None and self.init_from not in (names := preset_names()):
            raise choice("train.init_from", self.init_from, names)
        for task, step in (self.stop_at or {}).items():
            if not 1 <= step <= self.steps:
                raise ConfigError(f"train.stop_at.{task} must be a step in 1..steps ({self.steps}), got {step!r}")
        if not 0.0 <= self.pyramid_fraction <= 1.0:
            raise ConfigError(f"train.pyramid_fraction must be in [0, 1], got {self.pyramid_fraction!r}")


@dataclass
class PerformerChoice:
    recipe: str = "cpu"    # the cube performer that executes this preset's cube plans: the recipe
                           # params/performers/<recipe>.yaml (its committed checkpoints: performer_<recipe>/)

    def __post_init__(self):
        if self.recipe not in (names := performer_recipe_names()):
            raise choice("performer.recipe", self.recipe, names)


def performer_recipe_names() -> tuple[str, ...]:
    """The cube performer's recipes: the stems of params/performers/*.yaml."""
    return tuple(sorted(p.stem for p in (PARAMS_DIR / "performers").glob("*.yaml")))


@dataclass
class VisualChoice:
    recipe: str = "cpu"    # the visual maze's perception models (VAE, position estimator, inverse dynamics) this
                           # preset's visual plans use: params/visual/<recipe>.yaml (committed: checkpoints/visual_<recipe>/)

    def __post_init__(self):
        if self.recipe not in (names := visual_recipe_names()):
            raise choice("visual.recipe", self.recipe, names)


def visual_recipe_names() -> tuple[str, ...]:
    """The visual maze's perception recipes: the stems of params/visual/*.yaml."""
    return tuple(sorted(p.stem for p in (PARAMS_DIR / "visual").glob("*.yaml")))


@dataclass
class Preset:
    name: str
    denoiser: dict = field(default_factory=dict)   # DenoiserConfig fields except token_dim
    data: DataConfig = field(default_factory=DataConfig)
    schedule: ScheduleConfig = field(default_factory=ScheduleConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    performer: PerformerChoice = field(default_factory=PerformerChoice)
    visual: VisualChoice = field(default_factory=VisualChoice)


SECTIONS = {"denoiser": DenoiserConfig, "data": DataConfig, "schedule": ScheduleConfig, "train": TrainConfig,
            "performer": PerformerChoice, "visual": VisualChoice}
NOT_SECTIONS = ("base", "tasks")  # top-level keys of a preset file that `read_preset` does not merge
TRUE, FALSE = ("true", "yes", "1", "on"), ("false", "no", "0", "off", "")


def parse_bool(name: str, value) -> bool:
    """Parse a flag given as bool or string ("true"/"false"/...; papermill passes strings)."""
    if isinstance(value, bool):
        return value
    if isinstance(value, (int,)) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in TRUE + FALSE:
        return value.strip().lower() in TRUE
    raise ConfigError(f"{name} = {value!r} is not a boolean; use true or false")


def key_values(pairs, expected: str) -> dict[str, str]:
    """"key=value" strings -> {key: value string}; `expected` opens the error for a malformed pair."""
    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ConfigError(f"{expected}, got {pair!r}")
        out[key] = value
    return out


def parse_value(name: str, value, kind):
    """Coerce `value` to the annotated type `kind` (bool, int, float, str, X | None, list, dict)."""
    origin = typing.get_origin(kind)
    args = typing.get_args(kind)
    if args and type(None) in args:
        if value is None or (isinstance(value, str) and value.strip().lower() in ("none", "null")):
            return None
        kind = next(a for a in args if a is not type(None))
        origin, args = typing.get_origin(kind), typing.get_args(kind)
    if kind is bool:
        return parse_bool(name, value)
    if kind in (int, float):
        if isinstance(value, bool):
            raise ConfigError(f"{name} = {value!r} is not a number")
        try:
            out = kind(value) if not (kind is int and isinstance(value, str)) else int(float(value))
        except (TypeError, ValueError):
            raise ConfigError(f"{name} = {value!r} is not a{'n integer' if kind is int else ' number'}") from None
        if kind is int and float(value) != out:
            raise ConfigError(f"{name} = {value!r} is not an integer")
        return out
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{name} = {value!r} is not a string")
        return value
    if origin is dict:
        if isinstance(value, str):
            value = yaml.safe_load(value)
        if not isinstance(value, dict):
            raise ConfigError(f"{name} = {value!r} is not a mapping")
        return {parse_value(f"{name} key", k, args[0]): parse_value(f"{name}.{k}", v, args[1]) for k, v in value.items()}
    if origin in (list, tuple):
        if isinstance(value, str):
            value = yaml.safe_load(value)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{name} = {value!r} is not a list")
        return [parse_value(f"{name}[{i}]", v, args[0]) for i, v in enumerate(value)] if args else list(value)
    return value


def build(cls, name: str, values: dict):
    """Instantiate dataclass `cls` from `values`, rejecting unknown keys and parsing types."""
    hints = typing.get_type_hints(cls)
    fields = [f.name for f in dataclasses.fields(cls)]
    out = {}
    for key, value in (values or {}).items():
        if key not in fields:
            raise choice(f"{name} parameter", key, fields)
        out[key] = parse_value(f"{name}.{key}", value, hints[key])
    return out


def _lineage(name: str) -> list[tuple[str, dict]]:
    """[(preset, its file's sections: without `base` and `tasks`)] for `name`, its base, that
    preset's base, ... (nearest first); an unknown preset or a cycle of bases is named."""
    names, out = preset_names(), []
    while name is not None:
        if name not in names:
            raise choice(f"base of preset {out[-1][0]!r}:" if out else "preset", name, names)
        if name in (seen := [n for n, _ in out]):
            raise ConfigError(f"preset bases form a cycle: {' -> '.join(seen + [name])}")
        raw = _read_file(name)
        base = raw.get("base")
        out.append((name, {k: v for k, v in raw.items() if k not in NOT_SECTIONS}))
        name = None if base is None else str(base)
    return out


def read_preset(name: str) -> dict:
    """The sections of preset `name`'s file, with `base: <preset>` resolved.

    A preset that names a base starts from the base's sections (recursively) and replaces only the
    keys it sets, so a variant preset writes down just what it changes.
    """
    merged: dict = {}
    for _, raw in reversed(_lineage(name)):
        for section, values in raw.items():
            merged.setdefault(section, {}).update(values or {})
    return merged


def preset_lineage(name: str) -> tuple[str, ...]:
    """`name`, its base, that preset's base, ... (the presets `read_preset` merges, nearest first)."""
    return tuple(n for n, _ in _lineage(name))


def load_preset(name: str, overrides: dict | None = None) -> Preset:
    """Read preset `name` (its `base:` resolved by `read_preset`; its `tasks:` mapping checked, see
    `model_preset_for`); `overrides` = {"train.steps": 10, ...} replace values."""
    raw = read_preset(name)
    preset_tasks(name)
    for dotted, value in (overrides or {}).items():
        section, _, key = dotted.partition(".")
        if section not in SECTIONS:
            raise choice("preset section", section, SECTIONS)
        raw.setdefault(section, {})[key] = value
    unknown = set(raw) - set(SECTIONS)
    if unknown:
        raise choice("preset section", sorted(unknown)[0], SECTIONS)
    section = raw.get("denoiser") or {}
    denoiser = build(config_class(section.get("architecture", "transformer")), "denoiser", section)
    if "token_dim" in denoiser:
        raise ConfigError("denoiser.token_dim is derived from data.frame_stack and the task; do not set it")
    if "noise_levels" in denoiser:
        raise ConfigError("denoiser.noise_levels is derived from train.noise_levels; set that instead")
    return Preset(name=name, denoiser=denoiser,
                  data=DataConfig(**build(DataConfig, "data", raw.get("data"))),
                  schedule=ScheduleConfig(**build(ScheduleConfig, "schedule", raw.get("schedule"))),
                  train=TrainConfig(**build(TrainConfig, "train", raw.get("train"))),
                  performer=PerformerChoice(**build(PerformerChoice, "performer", raw.get("performer"))),
                  visual=VisualChoice(**build(VisualChoice, "visual", raw.get("visual"))))
