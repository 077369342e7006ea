"""Where trained denoisers live, which one a preset plans with on a task, and how one is trained.

Checkpoints: `<root>/<preset>/<task>/` (safetensors + config.json + train log); the committed ones
under `CHECKPOINTS_DIR` (checkpoints/). A preset's `tasks:` mapping (`mctd.config.model_preset_for`)
decides which preset's checkpoint it plans with on a task; `checkpoint_dir` is the bare layout.
Nothing under CHECKPOINTS_DIR is ever deleted here.
"""
from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

from mctd.config import Preset, load_preset, model_preset_for
from mctd.diffusion.data import PlanDataset
from mctd.diffusion.training import train
from mctd.errors import ConfigError
from mctd.diffusion.checkpoint import weights_id
from mctd.expert.evaluation import expert_policy
from mctd.tasks import ANT_TASKS, VISUAL_TASKS, get_dataset, pointmaze_data, visual_data
from mctd.tasks.visual_frames import BallCompositor
from mctd.visual.models import fit_readouts, maze_dir, models_root, read_recipe, readouts_stale
from mctd.visual.training import train_vae

CHECKPOINTS_DIR = Path(__file__).resolve().parent.parent / "checkpoints"
OPERATIONAL = ("threads", "checkpoint_every", "log_every")  # train keys that do not change the model


def checkpoint_dir(preset: str, task: str, root: Path | None = None) -> Path:
    """`<root>/<preset>/<task>` (root: CHECKPOINTS_DIR), the preset's own directory, no mapping."""
    return Path(root or CHECKPOINTS_DIR) / preset / task


def model_dir(preset: str, task: str, root: Path | None = None) -> Path:
    """The directory of the checkpoint `preset` plans `task` with (its `tasks:` mapping applied)."""
    return checkpoint_dir(model_preset_for(preset, task), task, root)


def has_checkpoint(preset: str, task: str, root: Path | None = None) -> bool:
    return (model_dir(preset, task, root) / "config.json").exists()


def is_committed(directory: Path) -> bool:
    return Path(directory).resolve().is_relative_to(CHECKPOINTS_DIR.resolve())


def ant_expert():
    """The committed ant expert (checkpoints/ant_expert/): (policy, weights id), the source of the ant data."""
    return expert_policy(CHECKPOINTS_DIR / "ant_expert")


def preset_dataset(preset: Preset, task: str, dataset_root: Path | None = None, progress: bool = True,
                   checkpoints_root: Path | None = None) -> PlanDataset:
    """`task`'s dataset as `preset` trains on it (its data section: frame stride, size, seed); a
    visual task's latents come from the preset's perception models under `checkpoints_root`,
    trained first if missing outside the committed checkpoints (`get_visual_models`)."""
    visual = {}
    if task in VISUAL_TASKS:
        visual["models_root"] = get_visual_models(preset.visual.recipe, task.removeprefix("visual-pointmaze-"),
                                                  checkpoints_root, train_if_missing=True,
                                                  dataset_root=dataset_root, progress=progress)
    if task in ANT_TASKS:  # the ant's navigate data: the committed expert's
        visual["expert"] = ant_expert()
    return get_dataset(task, frame_stride=preset.data.frame_stride, episodes=preset.data.episodes,
                       seed=preset.data.dataset_seed, root=dataset_root, progress=progress, size=preset.data.size,
                       **visual)


def get_visual_models(recipe: str, maze: str, root: Path | None = None, train_if_missing: bool = False,
                      dataset_root: Path | None = None, progress: bool = False) -> Path:
    """The folder `<root>/visual_<recipe>` (root: CHECKPOINTS_DIR) holding `maze`'s VAE, position
    estimator and inverse dynamics of params/visual/<recipe>.yaml. With `train_if_missing` the
    missing ones are made (the VAE trained or resumed, then the readouts fitted on its latents),
    except under CHECKPOINTS_DIR, whose models are made by `python -m mctd vae ... --export` and
    `python -m mctd readouts` (`make models`)."""
    folder = models_root(recipe, root)
    directory = maze_dir(maze, folder)
    vae_cfg, train_cfg, readout_cfg, episodes = read_recipe(recipe)
    vae_done = (directory / "vae" / "config.json").exists() and \
        json.loads((directory / "vae" / "config.json").read_text())["step"] >= train_cfg.steps
    stale = readouts_stale(directory, readout_cfg.encoding) if vae_done else "no finished VAE"
    if not stale:
        return folder
    if not train_if_missing or is_committed(directory):
        directory = directory.relative_to(CHECKPOINTS_DIR.parent) if is_committed(directory) else directory  # no machine path
        raise ConfigError(f"the {recipe!r} visual models of pointmaze-{maze} in {directory} are not ready ({stale}); make them "
                          f"with `python -m mctd vae --maze {maze} --recipe {recipe} --out runs/models/visual_{recipe}/"
                          f"pointmaze-{maze}/vae --export {directory / 'vae'}`, then `python -m mctd readouts --maze "
                          f"{maze} --recipe {recipe} --models {directory}`")
    if not vae_done:
        rec = pointmaze_data.recipe(maze, episodes=episodes)
        positions = pointmaze_data.load_or_generate(rec, dataset_root, progress)["observations"][..., :2]
        train_vae(positions, BallCompositor.for_maze(maze), directory / "vae", vae_cfg, train_cfg, data=rec,
                  progress=progress)
    fit_visual_readouts(maze, directory, readout_cfg, episodes, dataset_root, progress)
    return folder


def fit_visual_readouts(maze: str, directory: Path, config, episodes: int | None = None,
                        dataset_root: Path | None = None, progress: bool = False) -> dict:
    """Encode the navigate data (train and val) with `directory`/vae and fit the readouts into `directory`."""
    data = [visual_data.load_or_encode(maze, directory / "vae", split, config.seed, dataset_root, progress, episodes,
                                       config.encoding)
            for split in ("train", "val")]
    return fit_readouts(*data, directory, weights_id(directory / "vae"), maze, config)


def train_checkpoint(preset: Preset, task: str, out_dir: Path, dataset_root: Path | None = None,
                     progress: bool = True, max_steps: int | None = None, time_limit: float | None = None,
                     init_root: Path | None = None, device=None) -> dict:
    """Train (or resume) `preset`'s denoiser on `task`'s dataset into `out_dir`; return its config.

    `train.init_from` is read from `<init_root>/<init_from>/<task>` (init_root: CHECKPOINTS_DIR), so
    a retraining chain writing each stage under one root reads the previous stage from there.
    `max_steps`, `time_limit`, `device`: see `mctd.diffusion.training.train`.
    """
    dataset = preset_dataset(preset, task, dataset_root, progress, init_root)
    init_dir = checkpoint_dir(preset.train.init_from, task, init_root) if preset.train.init_from else None
    return train(preset, dataset, out_dir, progress, max_steps, time_limit, init_dir, device)


def get_checkpoint(preset: str, task: str, root: Path | None = None, train_if_missing: bool = False,
                   dataset_root: Path | None = None, progress: bool = False, init_root: Path | None = None) -> Path:
    """The directory of the checkpoint `preset` plans `task` with (see `model_dir`).

    With `train_if_missing` it is trained first if missing, resumed if it stopped short of its
    preset's last step (given its resume state), and, outside CHECKPOINTS_DIR only, retrained if it was
    trained with another recipe (an older version of the preset). A committed checkpoint of
    another recipe is never deleted: asked to train it, this raises ConfigError naming the
    differences; without `train_if_missing` any existing checkpoint is returned as it is.
    `init_root` (default: `root`) holds the init_from checkpoints of what is trained.
    """
    name = model_preset_for(preset, task)
    directory = checkpoint_dir(name, task, root)
    if (directory / "config.json").exists():
        if not train_if_missing:
            return directory
        changed = recipe_differences(directory, name) + latent_differences(directory, name, root)
        if changed and is_committed(directory):
            raise ConfigError(f"the committed checkpoint {directory} was trained with another {name!r} recipe "
                              f"({', '.join(changed)}); it is never retrained in place: train into another root "
                              f"(e.g. python -m mctd train --preset {name} --task {task} --out runs/models/{name}/{task})")
        finished = json.loads((directory / "config.json").read_text())["step"] >= load_preset(name).train.last_step(task)
        if not changed and (finished or not (directory / "train_state.pt").exists()):
            return directory  # an unfinished run without its resume state is kept as it is
        if changed:
            shutil.rmtree(directory)  # a locally trained checkpoint of an older recipe: retrain it
    elif not train_if_missing:
        raise ConfigError(f"no {name!r} checkpoint for {task!r} at {directory}; train it with "
                          f"`python -m mctd train --preset {name} --task {task} --out {directory}`")
    train_checkpoint(load_preset(name), task, directory, dataset_root, progress,
                     init_root=root if init_root is None else init_root)  # resumes a stopped run
    return directory


def recipe_differences(directory: Path, preset: str) -> list[str]:
    """The `section.key`s in which the checkpoint at `directory` was trained otherwise than
    `preset` says now (model, schedule, data, training; [] if none). Keys a checkpoint predates
    count as their defaults; OPERATIONAL keys do not count."""
    cfg = json.loads((directory / "config.json").read_text())
    p = load_preset(preset)
    want = dict(data=dataclasses.asdict(p.data), schedule=dataclasses.asdict(p.schedule),
                train={k: v for k, v in dataclasses.asdict(p.train).items() if k not in OPERATIONAL})
    out = [f"denoiser.{k}" for k, v in p.denoiser.items() if cfg["denoiser"].get(k) != v]
    for section, values in want.items():
        out += [f"{section}.{k}" for k, v in values.items() if cfg[section].get(k, v) != v]
    return out


def latent_differences(directory: Path, preset: str, root: Path | None = None) -> list[str]:
    """["data.latents"] when the visual-maze checkpoint at `directory` learnt the latents of another VAE
    or encoding than `preset`'s perception models under `root` give now (none yet, or not a visual
    task: [])."""
    cfg = json.loads((directory / "config.json").read_text())
    if cfg["task"] not in VISUAL_TASKS:
        return []
    recipe = load_preset(preset).visual.recipe
    vae_dir = maze_dir(cfg["task"].removeprefix("visual-pointmaze-"), models_root(recipe, root)) / "vae"
    if not (vae_dir / "config.json").exists():
        return []
    learnt, encoding = cfg["data"]["recipe"], read_recipe(recipe)[2].encoding
    same = learnt.get("vae") == weights_id(vae_dir) and learnt.get("encoding", "sample") == encoding
    return [] if same else ["data.latents"]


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
    for t in missing:
        print(f"no {model_preset_for(preset, t)!r} checkpoint for {t}: skipped")
    return have, missing
