"""One column of a sweep on one task, ready to play: its model and task loaded, its planner built,
the setting its episodes are keyed by (`mctd.eval.keys`), and the record an episode leaves.

The sequential sweep (`mctd.eval.sweep`) and Ray's workers (`mctd.eval.ray_pool`) build their cells
here, so both key and record an episode the same way.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

from mctd.checkpoints import ant_expert, get_checkpoint, get_visual_models, has_checkpoint
from mctd.config import load_preset
from mctd.diffusion.checkpoint import weights_id
from mctd.diffusion.model import PlanDenoiser
from mctd.errors import ConfigError
from mctd.eval.keys import SCHEMA, record_key, setting_hash
from mctd.planners.registry import build_planner, model_preset
from mctd.tasks import ANT_TASKS, CUBE_TASKS, VISUAL_TASKS, get_task
from mctd.performer.ant_task import ant_performer_missing, attach_ant_performer
from mctd.performer.cube_task import attach_performer, performer_missing
from mctd.tasks.visual_frames import sprites_id
from mctd.visual.models import maze_dir

# Column overrides that set up the task rather than the planner: cubes' `performer` (the cube count
# whose play data the performer learnt from; Table 2's parenthetical column uses "single"), the visual
# maze's `renderer` of its frames ("composite", the default, or "mujoco"), the ant's `performer_trial`,
# and a maze's `start_frames`, J's "stay at the start" span in planned frames (part of the key).
TASK_SETTINGS = ("performer", "renderer", "performer_trial", "start_frames")  # for the task, not the planner


def load_model_and_task(preset: str, task_name: str, checkpoints_root=None, train_if_missing=False, device=None):
    """The denoiser `preset` plans `task_name` with (its `tasks:` mapping applied) and the task, both
    on `device` (None: this process's, `mctd.devices.current`); a visual task sees through `preset`'s
    perception models (`visual.recipe`), whose VAE must be the one whose latents the denoiser learnt."""
    model = PlanDenoiser.load(get_checkpoint(preset, task_name, checkpoints_root, train_if_missing), device)
    if model.config["task"] != task_name:
        raise ConfigError(f"checkpoint for {model.config['task']!r} cannot plan {task_name!r}")
    if task_name not in VISUAL_TASKS:
        return model, get_task(task_name, frame_stride=model.frame_stride).to(model.device)
    folder = get_visual_models(load_preset(preset).visual.recipe, task_name.removeprefix("visual-pointmaze-"),
                               checkpoints_root, train_if_missing)
    task = get_task(task_name, frame_stride=model.frame_stride, models_root=folder)
    vae, learnt = weights_id(maze_dir(task.maze, folder) / "vae"), model.config["data"]["recipe"]
    if learnt["vae"] != vae:
        raise ConfigError(f"{preset}/{task_name} learnt the latents of VAE {learnt['vae']}, "
                          f"but {folder} holds VAE {vae}: retrain one of them")
    if learnt.get("encoding", "sample") != task.models.encoding:
        raise ConfigError(f"{preset}/{task_name} learnt {learnt.get('encoding', 'sample')!r} latents, but the readouts in "
                          f"{folder} were fitted on {task.models.encoding!r} ones: retrain one of them")
    return model, task.to(model.device)


def guidance_setting(task) -> dict:
    """The constants of a position task's guidance J (`PositionPlans.guidance_settings`), which its
    episodes hash; {} for a task whose J has none there (cubes)."""
    names = getattr(task, "guidance_settings", ())
    return {"guidance": {k: getattr(task, k) for k in names}} if names else {}


def perception_setting(task) -> dict:
    """What a visual task's episodes hash besides the planner and J: its perception models' weights,
    how its evaluator reads estimated positions, the renderer of its frames and, composited, the
    sprites' file."""
    directory = task.models.directory
    out = {"perception": ",".join(f"{n}:{weights_id(directory / n)}" for n in ("vae", "estimator", "inverse_dynamics")),
           "evaluator": dict({k: getattr(task, k) for k in task.evaluator_settings}, revision=task.evaluator_revision),
           "renderer": task.renderer}
    if task.renderer == "composite":
        out["sprites"] = sprites_id(task.maze)
    return out


def episode_setting(params: dict, preset: str, model, performer: dict | None = None, revision: int = 1) -> dict:
    """What an episode's key hashes besides task and method (`mctd.eval.keys`): the resolved planner
    parameters, the planner's code revision past 1 (`Planner.revision`), the planning model's preset,
    step and weights, and the task's (`performer`: the performer's identity, J's constants, a visual
    task's perception)."""
    return dict(params, preset=preset, checkpoint_step=model.config["step"], weights=model.config["weights_id"],
                **({"revision": revision} if revision > 1 else {}), **(performer or {}))


def with_start_frames(task, frames, label: str = "start_frames"):
    """A copy of maze `task` whose J holds its first `frames` planned frames at the start (the cached
    task is shared by every column); a ConfigError for a task whose J is not keyed by it, or a span < 1."""
    if "start_frames" not in getattr(task, "guidance_settings", ()):
        raise ConfigError(f"{label}: a start_frames setting is for the maze tasks, not {task.name}")
    if isinstance(frames, bool) or not isinstance(frames, int) or frames < 1:
        raise ConfigError(f"{label}: start_frames must be an int >= 1, got {frames!r}")
    task = copy.copy(task)
    task.start_frames = frames
    return task


@dataclass
class Cell:
    """One (task, column) of a sweep, ready to play episodes: the task (its performer or renderer
    attached), the planner, its open-loop horizon, the episodes' setting and its hash (`mctd.eval.keys`).
    `own_env`: the task renders its own frames (another renderer) and needs an env of its own."""
    task_name: str
    method: str
    task: object
    planner: object
    horizon: int
    setting: dict
    param_hash: str
    own_env: bool = False

    @property
    def plan_identity(self) -> str:
        """The hash of what this column's plans depend on besides their inputs: its episode setting
        less the ant's performer trial, which only the performer's noise follows (`mctd.eval.plan_memo`)."""
        return setting_hash(self.task_name, self.method, {k: v for k, v in self.setting.items() if k != "performer_trial"})


def prepare_cell(preset: str, task_name: str, label: str, method: str, params_override: dict,
                 checkpoints_root: Path | None = None, train_if_missing: bool = False, device=None,
                 loaded: dict | None = None) -> Cell | None:
    """The Cell of column (label, method, params_override) on `task_name`, or None (with a message)
    when its model or cube performer has no checkpoint and `train_if_missing` is off. `loaded`: a
    {(model preset, task): (model, task)} cache shared by calls (a worker loads each checkpoint once)."""
    mp = model_preset(method, preset, task_name)
    if not train_if_missing and not has_checkpoint(mp, task_name, checkpoints_root):
        print(f"no {mp!r} checkpoint for {task_name}: {label} skipped")
        return None
    if "performer" in params_override and task_name not in CUBE_TASKS:
        raise ConfigError(f"{label}: a performer setting is for cube tasks, not {task_name}")
    if "renderer" in params_override and task_name not in VISUAL_TASKS:
        raise ConfigError(f"{label}: a renderer setting is for visual tasks, not {task_name}")
    if "performer_trial" in params_override and task_name not in ANT_TASKS:
        raise ConfigError(f"{label}: a performer_trial setting is for ant tasks, not {task_name}")
    no_performer = task_name in CUBE_TASKS and performer_missing(task_name, preset, params_override.get(
        "performer"), checkpoints_root)
    no_ant_performer = task_name in ANT_TASKS and ant_performer_missing(task_name, preset, checkpoints_root)
    if (no_performer or no_ant_performer) and not train_if_missing:
        print(f"no {no_performer or no_ant_performer} checkpoint for {task_name}: {label} skipped")
        return None
    loaded = {} if loaded is None else loaded
    if (mp, task_name) not in loaded:
        loaded[(mp, task_name)] = load_model_and_task(mp, task_name, checkpoints_root, train_if_missing, device)
    model, task = loaded[(mp, task_name)]
    own_env = False
    planner_override = {k: v for k, v in params_override.items() if k not in TASK_SETTINGS}
    performer = {}
    if task_name in CUBE_TASKS:
        # a copy: the cached task is shared by every column of this task (a worker keeps them all)
        task, performer = attach_performer(copy.copy(task), preset, params_override.get("performer"), checkpoints_root,
                                           train_if_missing)
    elif task_name in ANT_TASKS:  # a copy, as for cubes
        task, performer = attach_ant_performer(copy.copy(task), preset, checkpoints_root,
                                               params_override.get("performer_trial", 0), train_if_missing,
                                               ant_expert)
    elif task_name in VISUAL_TASKS:
        own_env = params_override.get("renderer", task.renderer) != task.renderer  # its own env
        if own_env:
            task = get_task(task_name, frame_stride=task.frame_stride, models_root=task.models_root,
                            renderer=params_override["renderer"]).to(model.device)
        performer = perception_setting(task)
    if "start_frames" in params_override:
        task = with_start_frames(task, params_override["start_frames"], label)
    planner, horizon, params = build_planner(method, model, task, planner_override)
    if task_name in VISUAL_TASKS and horizon % task.frame_stride:
        raise ConfigError(f"{label}: open_loop_horizon {horizon} is not a multiple of {task_name}'s frame "
                          f"stride {task.frame_stride} (its inverse dynamics acts every stride steps)")
    setting = episode_setting(params, mp, model, {**performer, **guidance_setting(task)}, planner.revision)
    return Cell(task_name, method, task, planner, horizon, setting, setting_hash(task_name, method, setting), own_env)


def episode_record(cell: Cell, task_id: int, seed: int, outcome: dict) -> dict:
    """What the store keeps of one played episode: its outcome (`run_episode`), key and setting; an
    episode planned off the CPU records its device (its key does not hold it)."""
    device = cell.planner.model.device
    extra = {"device": str(device)} if device.type != "cpu" else {}
    return dict(outcome, **extra, key=record_key(cell.task_name, cell.method, cell.param_hash, task_id, seed),
                task=cell.task_name, method=cell.method, param_hash=cell.param_hash, schema=SCHEMA, task_id=task_id,
                seed=seed, params=cell.setting)
