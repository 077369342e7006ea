"""Sweeps on Ray (`mctd.eval.ray_pool`): a real local Ray instance plays the small preset's episodes
with the sequential sweep's records, and a worker killed mid-episode costs only that episode."""
import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from mctd.errors import ConfigError
from mctd.eval import ray_pool
from mctd.eval.executor import Executor
from mctd.eval.store import EpisodeStore
from mctd.eval.sweep import run_sweep

ray = pytest.importorskip("ray")

COLUMNS = [("Diffusion Forcing", "diffusion_forcing", {}), ("MCTD", "mctd", {"max_search": 4})]
TASK_IDS, SEEDS = [1, 2], [0, 1, 2]
SAME = ("key", "param_hash", "params", "success", "steps", "nfe", "searches", "replans")


def sweep(store_path: Path, root: Path, executor: Executor) -> list[dict]:
    return run_sweep(EpisodeStore(store_path), "small", ["pointmaze-medium"], [], TASK_IDS, SEEDS, checkpoints_root=root,
                     variants=COLUMNS, executor=executor)


@pytest.fixture(scope="module")
def root(small_ckpt):
    return small_ckpt.parent.parent  # <root>/small/pointmaze-medium


@pytest.fixture(scope="module")
def sequential(root, tmp_path_factory):
    return {r["key"]: r for r in sweep(tmp_path_factory.mktemp("seq") / "episodes.jsonl", root, Executor())}


@pytest.fixture(scope="module")
def local_ray():
    ray_pool.start_ray(cpus=2)
    yield Executor("ray", workers=2)
    ray_pool.stop()


def stored_keys(path: Path) -> list[str]:
    return [json.loads(line)["key"] for line in path.read_text().splitlines()]


def test_ray_plays_the_sequential_records(root, sequential, local_ray, tmp_path):
    path = tmp_path / "episodes.jsonl"
    records = sweep(path, root, local_ray)
    assert len(records) == len(sequential) == len(COLUMNS) * len(TASK_IDS) * len(SEEDS)
    for r in records:
        assert {k: r[k] for k in SAME} == {k: sequential[r["key"]][k] for k in SAME}
    assert sorted(stored_keys(path)) == sorted(sequential)
    again = sweep(path, root, local_ray)  # resumes: nothing left to play, the same records
    assert [r["key"] for r in again] == [r["key"] for r in records] and len(stored_keys(path)) == len(sequential)


def playing(pids: set[int]) -> int | None:
    """The one of `pids` (our pool's workers) inside an episode (Ray titles a worker by its method)."""
    for pid in pids:
        try:
            if Path(f"/proc/{pid}/cmdline").read_bytes().startswith(b"ray::EpisodeWorker.play"):
                return pid
        except OSError:
            continue
    return None


def test_a_killed_worker_costs_only_its_episode(root, sequential, local_ray, tmp_path, capsys):
    path, killed = tmp_path / "episodes.jsonl", []
    pool = ray_pool.worker_pool(local_ray, "cpu")
    pids = {int(who.rpartition(":")[2]) for who in ray.get([w.ready.remote() for w in pool])}

    def kill_one_mid_episode():
        deadline = time.time() + 300
        while not killed and time.time() < deadline:
            pid = playing(pids) if path.exists() and path.read_text().count("\n") >= 1 else None
            if pid:
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one_mid_episode, daemon=True)
    killer.start()
    records = sweep(path, root, local_ray)
    killer.join(timeout=1)
    assert killed, "no worker was caught inside an episode"
    assert sorted(stored_keys(path)) == sorted(sequential)
    for r in records:
        assert {k: r[k] for k in SAME} == {k: sequential[r["key"]][k] for k in SAME}
    # 12 episodes played to the end, each once; the killed one handed out again
    assert f"ray: {len(sequential)} episodes on 2 workers" in (out := capsys.readouterr().out)
    assert "1 handed out again after a worker died; 0 missing" in out


def test_executor_settings_are_checked(tmp_path, capsys):
    from mctd.__main__ import main

    store = tmp_path / "episodes.jsonl"
    code = main(["sweep", "--preset", "small", "--tasks", "pointmaze-medium", "--methods", "mctd", "--store", str(store),
                 "--executor", "dask"])
    assert code == 2 and "unknown executor 'dask'" in capsys.readouterr().err and not store.exists()
    with pytest.raises(ConfigError, match="unknown executor 'dask'; valid choices: sequential, ray"):
        Executor("dask")
    with pytest.raises(ConfigError, match="needs executor 'ray'"):
        Executor("sequential", workers=2)
    with pytest.raises(ConfigError, match="workers must be a count >= 1"):
        Executor("ray", workers=0)


def test_nothing_imports_ray_without_the_ray_executor():
    import subprocess
    import sys

    code = "import sys, mctd.eval.sweep, mctd.notebook, mctd.__main__; print('ray' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "False"
