"""A sweep's missing episodes on Ray: a pool of workers, each holding the models it has loaded.

Each worker (a Ray actor, one CPU and one torch thread) builds a column's `Cell` the first time it
plays one of its episodes and keeps it, so it loads each (model preset, task) checkpoint once. The
driver keeps every worker busy with one episode at a time and appends each record to the episode
store as it comes back: the store has one writer and a killed sweep resumes as a sequential one
does. A worker that dies (killed, out of memory, its node lost) loses its one in-flight episode;
Ray restarts it and the episode is handed out again, up to `Executor.retries` times, then reported
missing; a finished episode is never played twice. A worker keys its episodes itself and must agree
with the driver (the same checkout on every node), else the sweep stops.

Ray is imported only here, and only when a sweep runs with executor "ray".
"""
from __future__ import annotations

import json
import os
import socket
import time
from collections import Counter, deque

import torch
from tqdm import tqdm

from mctd import devices
from mctd.eval.cells import episode_record, prepare_cell
from mctd.eval.episodes import run_episode
from mctd.eval.plan_memo import PlanMemo
from mctd.eval.executor import Executor
from mctd.eval.keys import record_key
from mctd.eval.store import EpisodeStore

_POOLS: dict[tuple, list] = {}  # (executor, device) -> worker handles, kept for the process's later sweeps
REVIVE_SECONDS = 300.0          # how long a dead worker may take to come back (Ray restarts it) before it is dropped
PING_SECONDS = 5.0              # how often the driver looks at workers that have not answered since they died


class EpisodeWorker:
    """Plays episodes of any column on `device`, keeping every Cell (and env) it has built."""

    def __init__(self, device: str = "cpu"):
        torch.set_num_threads(1)
        devices.use(device)
        self.loaded, self.cells, self.envs = {}, {}, {}
        self.memo = PlanMemo()  # trials of one (task, seed) that land here replay their common plans

    def ready(self) -> str:
        """Who this worker is (host:pid); answering at all says it is alive."""
        return f"{socket.gethostname()}:{os.getpid()}"

    def play(self, spec: dict, task_id: int, seed: int) -> tuple[dict, str]:
        """One episode of the column `spec` (run_sweep's): its store record and who played it."""
        name = json.dumps([spec[k] for k in ("preset", "checkpoints_root", "task_name", "label", "method",
                                              "params_override")], sort_keys=True, default=str)
        if name not in self.cells:
            cell = prepare_cell(spec["preset"], spec["task_name"], spec["label"], spec["method"],
                                spec["params_override"], spec["checkpoints_root"], spec["train_if_missing"],
                                loaded=self.loaded)
            if cell is None:
                raise RuntimeError(f"{socket.gethostname()} has no checkpoint for {spec['label']} on {spec['task_name']}")
            self.cells[name], self.envs[name] = cell, cell.task.make_env()
        cell = self.cells[name]
        if cell.param_hash != spec["param_hash"]:
            raise RuntimeError(f"{socket.gethostname()} keys {spec['label']} on {spec['task_name']} as "
                               f"{cell.param_hash}, the driver as {spec['param_hash']}: run one checkout everywhere")
        outcome = run_episode(cell.task, self.memo.for_cell(cell), task_id, seed, cell.horizon,
                              env=self.envs[name])
        return episode_record(cell, task_id, seed, outcome), self.ready()


def start_ray(address: str | None = None, cpus: int | None = None) -> None:
    """Join the Ray cluster at `address`, or start a local instance with `cpus` CPUs (None: all).

    A local instance runs its workers at normal priority: Ray's default niceness (15) let two
    training jobs on this 2-core machine starve an episode worker to ~5 % of a core (measured)."""
    import ray

    if address is None:
        os.environ.setdefault("RAY_worker_niceness", "0")
    ray.init(address=address, num_cpus=(cpus or os.cpu_count()) if address is None else None,
             include_dashboard=False, log_to_driver=False, configure_logging=False,
             runtime_env={"env_vars": {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "OMP_NUM_THREADS": "1"}})


def worker_pool(executor: Executor, device: str = "cpu") -> list:
    """This process's Ray workers for `executor` on `device`, started (with Ray itself) on first use
    and each checked alive; one pool at a time (a new one ends the last, whose CPUs it needs). A
    worker that cannot start is an error naming why."""
    import ray
    from ray.exceptions import RayActorError

    if not ray.is_initialized():
        start_ray(executor.address, executor.workers)
    key = (executor, device)
    if key not in _POOLS:
        for old in _POOLS.values():
            for worker in old:
                ray.kill(worker)
        _POOLS.clear()
        n = executor.workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        remote = ray.remote(num_cpus=1, max_restarts=-1)(EpisodeWorker)
        pool = [remote.remote(device) for _ in range(n)]
        try:
            ray.get([w.ready.remote() for w in pool])
        except RayActorError as e:
            for worker in pool:
                ray.kill(worker)
            raise RuntimeError(f"a Ray episode worker on {device} could not start: {e}") from None
        _POOLS[key] = pool
    return _POOLS[key]


def stop() -> None:
    """End this process's workers and its Ray connection (a local instance stops with it)."""
    import ray

    _POOLS.clear()
    if ray.is_initialized():
        ray.shutdown()


def run_on_ray(store: EpisodeStore, jobs: list[tuple[dict, tuple[int, int]]], executor: Executor, device=None,
               progress: bool = True) -> dict:
    """Play `jobs` [(column spec, (task id, seed))] on the pool, appending each record to `store`;
    returns what happened: episodes played, retried after a worker died, missing, per worker, seconds."""
    import ray
    from ray.exceptions import RayActorError

    t0 = time.perf_counter()
    pool = worker_pool(executor, str(devices.resolve(device)))  # the driver's device unless told
    queue, busy, idle = deque(range(len(jobs))), {}, list(pool)  # jobs by index
    reviving = {}  # ping -> (worker, when it died): a dead worker takes work again once it answers
    tries, by_worker, missing, lost = Counter(), Counter(), [], []
    bar = tqdm(total=len(jobs), desc=f"{len(jobs)} episodes on {len(pool)} Ray workers", disable=not progress)

    def give_up(job):
        spec, (task_id, seed) = jobs[job]
        missing.append(job)
        store.mark_missing(record_key(spec["task_name"], spec["method"], spec["param_hash"], task_id, seed))
        bar.update(1)

    def drop(worker):  # never came back: the pool goes on without it, this sweep and later ones
        lost.append(worker)
        pool.remove(worker)
        ray.kill(worker)

    while queue and (idle or reviving) or busy:
        while queue and idle:
            worker, job = idle.pop(), queue.popleft()
            spec, (task_id, seed) = jobs[job]
            busy[worker.play.remote(spec, task_id, seed)] = (worker, job)
        ready, _ = ray.wait(list(busy) + list(reviving), num_returns=1, timeout=PING_SECONDS if reviving else None)
        if not ready:  # only pings outstanding and none answered: drop the workers down too long
            for ref, (worker, died) in list(reviving.items()):
                if time.perf_counter() - died > REVIVE_SECONDS:
                    del reviving[ref]
                    drop(worker)
            continue
        ref = ready[0]
        if ref in reviving:  # a restarted worker answering, or still down
            worker, died = reviving.pop(ref)
            try:
                ray.get(ref)
                idle.append(worker)
            except RayActorError:
                if time.perf_counter() - died > REVIVE_SECONDS:
                    drop(worker)
                else:  # ask again (a call to a restarting actor may fail at once)
                    time.sleep(PING_SECONDS / 10)
                    reviving[worker.ready.remote()] = (worker, died)
            continue
        worker, job = busy.pop(ref)
        try:
            record, who = ray.get(ref)
        except RayActorError:  # the worker died with this episode in flight; Ray restarts it
            reviving[worker.ready.remote()] = (worker, time.perf_counter())
            tries[job] += 1
            if tries[job] <= executor.retries:
                queue.appendleft(job)
            else:
                give_up(job)
            continue
        idle.append(worker)
        store.append(record)
        by_worker[who] += 1
        bar.update(1)
    for job in list(queue):  # every worker lost
        give_up(job)
    bar.close()
    report = dict(episodes=sum(by_worker.values()), retried=sum(tries.values()), missing=len(missing),
                  workers=len(pool), lost_workers=len(lost), per_worker=dict(by_worker), seconds=round(time.perf_counter() - t0, 2))
    if progress:
        print(f"ray: {report['episodes']} episodes on {len(pool)} workers in {report['seconds']:.0f} s; "
              f"{report['retried']} handed out again after a worker died; {report['missing']} missing", flush=True)
    return report
