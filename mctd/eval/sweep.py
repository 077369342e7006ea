"""Tasks x methods x task ids x seeds, resumable through the episode store; aggregation to tables."""
from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm  # plain text bars: no ipywidgets warning (and its machine path) in notebooks

from mctd.checkpoints import has_checkpoint
from mctd.config import preset_names
from mctd.errors import ConfigError, choice
from mctd.eval.cells import episode_record, prepare_cell
from mctd.eval.episodes import run_episode
from mctd.eval.executor import Executor, current as current_executor
from mctd.eval.keys import record_key
from mctd.eval.plan_memo import PlanMemo
from mctd.eval.ray_pool import run_on_ray
from mctd.eval.store import EpisodeStore
from mctd.eval.tables import row
from mctd.planners.registry import LABELS, METHODS, model_preset
from mctd.tasks import ANT_TASKS, CUBE_TASKS, TASKS
from mctd.performer.ant_task import ant_performer_missing
from mctd.performer.cube_task import performer_missing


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


def run_sweep(store: EpisodeStore, preset: str, tasks: list[str], methods: list[str], task_ids: list[int],
              seeds: list[int], overrides: dict | None = None, checkpoints_root: Path | None = None,
              train_if_missing: bool = False, progress: bool = True, threads: int = 1,
              variants: list[tuple[str, str, dict]] | None = None, run_missing: bool = True,
              device=None, executor: Executor | None = None) -> list[dict]:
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
    `mctd.devices`). `executor` (None: this process's, `mctd.eval.executor.current`): "sequential"
    plays the episodes here, in order; "ray" hands the missing ones to Ray workers
    (`mctd.eval.ray_pool`) and appends their records here as they come back.
    """
    variants = variants or method_variants(methods, overrides)
    check_sweep(preset, tasks, [method for _, method, _ in variants], seeds, task_ids)
    executor = executor or current_executor()
    torch.set_num_threads(threads)
    wanted, remote, queued = [], [], set()  # (key, label) of every episode; the episodes left to Ray, their keys
    memo = PlanMemo()  # an ant's performer trials replay their common plans (mctd.eval.plan_memo)
    for task_name in tasks:
        env, loaded = None, {}
        for label, method, params_override in variants:
            cell = prepare_cell(preset, task_name, label, method, params_override, checkpoints_root, train_if_missing,
                                device, loaded)
            if cell is None:
                continue
            env_here = None  # made when an episode runs
            # Seed-major order: a sweep stopped early leaves whole seeds (all tasks), so its
            # per-seed success rates stay unbiased.
            jobs = list(dict.fromkeys((i, s) for s in seeds for i in task_ids))  # a repeated seed plays once
            keys = {job: record_key(task_name, method, cell.param_hash, *job) for job in jobs}
            to_run = [job for job in jobs if keys[job] not in store]
            for job in to_run if not run_missing else ():
                store.mark_missing(keys[job])  # counted by the notebooks' closing line
            wanted += [(keys[job], label) for job in jobs]
            if not run_missing or not to_run:
                continue
            if executor.kind == "ray":
                spec = dict(preset=preset, task_name=task_name, label=label, method=method,
                            params_override=params_override, train_if_missing=train_if_missing, param_hash=cell.param_hash,
                            checkpoints_root=None if checkpoints_root is None else str(Path(checkpoints_root).resolve()))
                fresh = [job for job in to_run if keys[job] not in queued]  # two columns of one setting: once
                queued.update(keys[job] for job in fresh)
                remote += [(spec, job) for job in fresh]
                continue
            # a bar only for episodes that run: a table built from stored ones prints nothing per sweep
            planner = memo.for_cell(cell)
            for task_id, seed in tqdm(to_run, desc=f"{task_name} {label}: {len(to_run)} episodes to run",
                                      disable=not progress):
                if env_here is None:
                    env_here = cell.task.make_env() if cell.own_env else (env := env or cell.task.make_env())
                rec = run_episode(cell.task, planner, task_id, seed, cell.horizon, env=env_here)
                store.append(episode_record(cell, task_id, seed, rec))
            if cell.own_env and env_here is not None:
                env_here.close()
        if env is not None:
            env.close()
    if remote:
        run_on_ray(store, remote, executor, device, progress)
    return [dict(store.get(key), label=label) for key, label in wanted if key in store]


def missing_models(preset: str, tasks: list[str], methods: list[str], root: Path | None = None) -> list[str]:
    """'<model preset>/<task>' for each (task, method) that has no checkpoint to plan with."""
    need = sorted({(model_preset(m, preset, t), t) for t in tasks for m in methods})
    performers = sorted(({performer_missing(t, preset, None, root) for t in tasks if t in CUBE_TASKS}
                         | {ant_performer_missing(t, preset, root) for t in tasks if t in ANT_TASKS}) - {None})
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
