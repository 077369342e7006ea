"""Tasks x methods x task ids x seeds, resumable through the episode store; aggregation to tables."""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm  # plain text bars: no ipywidgets warning (and its machine path) in notebooks

from mctd.checkpoints import get_checkpoint, get_visual_models, has_checkpoint
from mctd.config import load_preset, preset_names
from mctd.diffusion.checkpoint import weights_id
from mctd.diffusion.model import PlanDenoiser
from mctd.errors import ConfigError, choice
from mctd.eval.episodes import run_episode
from mctd.eval.keys import SCHEMA, record_key, setting_hash
from mctd.eval.store import EpisodeStore
from mctd.eval.tables import row
from mctd.planners.registry import LABELS, METHODS, build_planner, model_preset
from mctd.tasks import CUBE_TASKS, TASKS, VISUAL_TASKS, get_task
from mctd.performer.cube_task import attach_performer, performer_missing
from mctd.tasks.visual_frames import sprites_id
from mctd.visual.models import maze_dir

# Column overrides that set up the task rather than the planner: cubes' `performer` (the cube count
# whose play data the performer learnt from; Table 2's parenthetical column uses "single"), the visual
# maze's `renderer` of its frames ("composite", the default, or "mujoco").
TASK_SETTINGS = ("performer", "renderer")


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
    vae = weights_id(maze_dir(task.maze, folder) / "vae")
    if model.config["data"]["recipe"]["vae"] != vae:
        raise ConfigError(f"{preset}/{task_name} learnt the latents of VAE {model.config['data']['recipe']['vae']}, "
                          f"but {folder} holds VAE {vae}: retrain one of them")
    return model, task.to(model.device)


def perception_setting(task) -> dict:
    """What a visual task's episodes hash besides the planner: its perception models' weights, the
    renderer of its frames and, composited, the sprites' file."""
    directory = task.models.directory
    out = {"perception": ",".join(f"{n}:{weights_id(directory / n)}" for n in ("vae", "estimator", "inverse_dynamics")),
           "renderer": task.renderer}
    if task.renderer == "composite":
        out["sprites"] = sprites_id(task.maze)
    return out


def method_variants(methods: list[str], overrides: dict | None = None) -> list[tuple[str, str, dict]]:
    """(label, method, overrides) for plain method names, labelled as in the paper's tables."""
    return [(LABELS.get(m, m), m, (overrides or {}).get(m, {})) for m in methods]


TASK_IDS = (1, 2, 3, 4, 5)  # every task's evaluation tasks (OGBench's five)
MAX_SEED = 2 ** 32 // 1000 - 1  # run_episode seeds numpy with the seed and torch with seed * 1000 + task id


def check_sweep(preset: str, tasks: list[str], methods: list[str], seeds: list[int] = (),
                task_ids: list[int] = ()) -> None:
    """Refuse an unknown preset, task, method or task id (ConfigError naming the valid ones) or a
    seed outside 0..MAX_SEED before anything runs."""
    named = (("preset", [preset], preset_names()), ("task", tasks, TASKS), ("method", methods, METHODS))
    for kind, values, valid in named:
        for value in values:
            if value not in valid:
                raise choice(kind, value, valid)
    for task_id in task_ids:
        if task_id not in TASK_IDS:
            raise choice("task id", task_id, TASK_IDS)
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
            raise ConfigError(f"seeds must be whole numbers in 0..{MAX_SEED}, got {seed!r}")


def episode_setting(params: dict, preset: str, model, performer: dict | None = None, revision: int = 1) -> dict:
    """What an episode's key hashes besides task and method (`mctd.eval.keys`): the resolved planner
    parameters, the planner's code revision past 1 (`Planner.revision`), the planning model's preset,
    step and weights, and the cube performer's identity."""
    return dict(params, preset=preset, checkpoint_step=model.config["step"], weights=model.config["weights_id"],
                **({"revision": revision} if revision > 1 else {}), **(performer or {}))


def run_sweep(store: EpisodeStore, preset: str, tasks: list[str], methods: list[str], task_ids: list[int],
              seeds: list[int], overrides: dict | None = None, checkpoints_root: Path | None = None,
              train_if_missing: bool = False, progress: bool = True, threads: int = 1,
              variants: list[tuple[str, str, dict]] | None = None, run_missing: bool = True,
              device=None) -> list[dict]:
    """Run every missing episode; return all records of this sweep (old and new).

    `run_missing=False` only collects the stored records (tables from a partial sweep). A method
    whose model has no checkpoint for a task (and `train_if_missing` is off) is skipped with a
    message; `missing_models` lists those pairs for provenance files. Records store the preset
    whose checkpoint planned (`params.preset`, the `tasks:` mapping applied). An unknown preset,
    task or method is a ConfigError before anything runs.

    `variants` [(label, method, overrides)] replaces `methods`/`overrides` when one method appears
    with several settings (ablations). `threads`: torch CPU threads while planning; batch-1
    denoiser calls gain nothing from more on our 2-core machines and lose a lot when other jobs
    share the cores (measured, README). `device`: where the denoiser plans (None: this process's,
    `mctd.devices`); an episode planned off the CPU records its device (its key does not hold it).
    """
    variants = variants or method_variants(methods, overrides)
    check_sweep(preset, tasks, [method for _, method, _ in variants], seeds, task_ids)
    torch.set_num_threads(threads)
    out = []
    for task_name in tasks:
        env = None
        for label, method, params_override in variants:
            mp = model_preset(method, preset, task_name)
            if not train_if_missing and not has_checkpoint(mp, task_name, checkpoints_root):
                print(f"no {mp!r} checkpoint for {task_name}: {label} skipped")
                continue
            if "performer" in params_override and task_name not in CUBE_TASKS:
                raise ConfigError(f"{label}: a performer setting is for cube tasks, not {task_name}")
            if "renderer" in params_override and task_name not in VISUAL_TASKS:
                raise ConfigError(f"{label}: a renderer setting is for visual tasks, not {task_name}")
            no_performer = task_name in CUBE_TASKS and performer_missing(task_name, preset, params_override.get(
                "performer"), checkpoints_root)
            if no_performer and not train_if_missing:
                print(f"no {no_performer} checkpoint for {task_name}: {label} skipped")
                continue
            model, task = load_model_and_task(mp, task_name, checkpoints_root, train_if_missing, device)
            own_env = False
            planner_override = {k: v for k, v in params_override.items() if k not in TASK_SETTINGS}
            performer = {}
            if task_name in CUBE_TASKS:
                task, performer = attach_performer(task, preset, params_override.get("performer"), checkpoints_root,
                                                   train_if_missing)
            elif task_name in VISUAL_TASKS:
                own_env = params_override.get("renderer", task.renderer) != task.renderer  # its own env
                if own_env:
                    task = get_task(task_name, frame_stride=task.frame_stride, models_root=task.models_root,
                                    renderer=params_override["renderer"]).to(model.device)
                performer = perception_setting(task)
            env_here = None  # made when an episode runs
            planner, horizon, params = build_planner(method, model, task, planner_override)
            if task_name in VISUAL_TASKS and horizon % task.frame_stride:
                raise ConfigError(f"{label}: open_loop_horizon {horizon} is not a multiple of {task_name}'s frame "
                                  f"stride {task.frame_stride} (its inverse dynamics acts every stride steps)")
            setting = episode_setting(params, mp, model, performer, planner.revision)
            h = setting_hash(task_name, method, setting)
            # Seed-major order: a sweep stopped early leaves whole seeds (all tasks), so its
            # per-seed success rates stay unbiased.
            jobs = [(i, s) for s in seeds for i in task_ids]
            to_run = sum(record_key(task_name, method, h, i, s) not in store for i, s in jobs) if run_missing else 0
            # a bar only for episodes that run: a table built from stored ones prints nothing per sweep
            for task_id, seed in tqdm(jobs, desc=f"{task_name} {label}: {to_run} episodes to run",
                                      disable=not progress or to_run == 0):
                key = record_key(task_name, method, h, task_id, seed)
                if key not in store and not run_missing:
                    store.mark_missing(key)  # counted by the notebooks' closing line
                    continue
                if key not in store:
                    if env_here is None:
                        env_here = task.make_env() if own_env else (env := env or task.make_env())
                    rec = run_episode(task, planner, task_id, seed, horizon, env=env_here)
                    if model.device.type != "cpu":
                        rec["device"] = str(model.device)
                    store.append(dict(rec, key=key, task=task_name, method=method, param_hash=h, schema=SCHEMA,
                                      task_id=task_id, seed=seed, params=setting))
                out.append(dict(store.get(key), label=label))
            if own_env and env_here is not None:
                env_here.close()
        if env is not None:
            env.close()
    return out


def missing_models(preset: str, tasks: list[str], methods: list[str], root: Path | None = None) -> list[str]:
    """'<model preset>/<task>' for each (task, method) that has no checkpoint to plan with."""
    need = sorted({(model_preset(m, preset, t), t) for t in tasks for m in methods})
    performers = sorted({performer_missing(t, preset, None, root) for t in tasks if t in CUBE_TASKS} - {None})
    return [f"{p}/{t}" for p, t in need if not has_checkpoint(p, t, root)] + performers


def checkpoint_steps(records: list[dict]) -> dict[str, list[int]]:
    """'<model preset>/<task>' -> the training steps of the checkpoints its episodes planned with
    (for provenance: a table built while a model was still training says so)."""
    steps = defaultdict(set)
    for r in records:
        steps[f"{r['params']['preset']}/{r['task']}"].add(r["params"]["checkpoint_step"])
    return {k: sorted(v) for k, v in sorted(steps.items())}


def success_rows(records: list[dict], setting: str, task_ids: list[int] | None = None) -> list[dict]:
    """Table-1 style: per (task, method), success averaged over task ids for each seed, then the mean
    and *population* std over seeds (the paper's "98 +- 6" = 9 seeds at 100%, one at 80%). A cell
    with no complete seed (see `seed_success`) has no row."""
    groups = defaultdict(list)
    for r in records:
        groups[(r["task"], r["label"])].append(r)
    cells = {key: seed_success(recs, task_ids) for key, recs in groups.items()}
    return [row(task, label, setting, "success", v) for (task, label), v in cells.items() if v]


def seed_success(records: list[dict], task_ids: list[int] | None = None) -> list[float]:
    """Success averaged over task ids for each seed (in seed order). A seed cut short by a stopped
    sweep is left out: one lacking any of `task_ids` (default: every task id the records hold)."""
    by_seed = defaultdict(dict)
    for r in records:
        by_seed[r["seed"]][r.get("task_id")] = r["success"]
    wanted = set(task_ids) if task_ids else {r.get("task_id") for r in records}
    return [float(np.mean([v[t] for t in wanted])) for _, v in sorted(by_seed.items()) if wanted <= set(v)]


def cost_rows(records: list[dict], setting: str) -> list[dict]:
    """Per (task, method): planning seconds, NFE and searches per episode (mean, std over episodes),
    and the median planning seconds and NFE (`*_median`: value = the median, std 0, n = episodes;
    a few searches that spend their whole budget dominate the means)."""
    groups = defaultdict(list)
    for r in records:
        groups[(r["task"], r["label"])].append(r)
    rows = []
    for (task, label), recs in groups.items():
        for metric in ("planning_seconds", "nfe", "searches"):
            rows.append(row(task, label, setting, metric, [r[metric] for r in recs]))
        for metric in ("planning_seconds", "nfe"):
            median = float(np.median([r[metric] for r in recs]))
            rows.append(dict(row(task, label, setting, f"{metric}_median", [median]), n=len(recs)))
    return rows
