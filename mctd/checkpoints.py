"""Where trained denoisers live and how a notebook gets one.

Committed checkpoints: `checkpoints/<preset>/<task>/` (safetensors + config.json + train log).
"""
from __future__ import annotations

from pathlib import Path

from mctd.config import load_preset
from mctd.errors import ConfigError

CHECKPOINTS_DIR = Path(__file__).resolve().parent.parent / "checkpoints"


def checkpoint_dir(preset: str, task: str, root: Path | None = None) -> Path:
    return Path(root or CHECKPOINTS_DIR) / preset / task


def has_checkpoint(preset: str, task: str, root: Path | None = None) -> bool:
    return (checkpoint_dir(preset, task, root) / "config.json").exists()


def get_checkpoint(preset: str, task: str, root: Path | None = None, train_if_missing: bool = False,
                   dataset_root: Path | None = None, progress: bool = False) -> Path:
    """The checkpoint directory for (preset, task); with `train_if_missing`, trains it first if it
    is missing, resumes it if it stopped short of the preset's steps (given its resume state), and
    retrains it only if it was trained with another recipe (an older version of the preset)."""
    directory = checkpoint_dir(preset, task, root)
    if (directory / "config.json").exists():
        recipe, finished = _matches_preset(directory, preset)
        resumable = (directory / "train_state.pt").exists()
        if not train_if_missing or (recipe and (finished or not resumable)):
            return directory  # an unfinished run without its resume state is kept as it is
        if not recipe:
            import shutil

            shutil.rmtree(directory)  # a locally trained checkpoint of an older preset: retrain it
    if not train_if_missing:
        raise ConfigError(f"no {preset!r} checkpoint for {task!r} at {directory}; train it with "
                          f"`python -m mctd train --preset {preset} --task {task} --out {directory}`")
    from mctd.diffusion.training import train

    train(load_preset(preset), task, directory, dataset_root, progress=progress)  # resumes a stopped run
    return directory


def _matches_preset(directory: Path, preset: str) -> tuple[bool, bool]:
    """(trained with the preset's recipe as it is now: model, schedule, data, training; reached its steps)."""
    import dataclasses
    import json

    cfg = json.loads((directory / "config.json").read_text())
    p = load_preset(preset)
    data = {k: cfg["data"].get(k) for k in dataclasses.asdict(p.data)}
    train = {k: cfg["train"].get(k, v) for k, v in dataclasses.asdict(p.train).items()}
    recipe = (data == dataclasses.asdict(p.data) and cfg["schedule"] == dataclasses.asdict(p.schedule)
              and all(cfg["denoiser"].get(k) == v for k, v in p.denoiser.items())
              and train == dataclasses.asdict(p.train))
    return recipe, cfg["step"] >= p.train.steps


def split_available(preset: str, mazes: list[str], root: Path | None = None,
                    train_if_missing: bool = False) -> tuple[list[str], list[str]]:
    """(point-maze tasks with a checkpoint, tasks without one); prints the missing ones.

    With `train_if_missing` every task is available. Notebooks run the available tasks and report
    the missing ones in their output and provenance instead of failing halfway through a long run.
    """
    tasks = [f"pointmaze-{m}" for m in mazes]
    if train_if_missing:
        return tasks, []
    have = [t for t in tasks if has_checkpoint(preset, t, root)]
    missing = [t for t in tasks if t not in have]
    if missing:
        print(f"no {preset!r} checkpoint for {', '.join(missing)}: skipped")
    return have, missing
