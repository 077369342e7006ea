"""Offline datasets written and read as episode arrays: chunked, resumable, atomic (every task).

`generate` rolls episodes out in chunks, each chunk with its own seed stream and written atomically,
so a killed run resumes from its last finished chunk and equals an uninterrupted one; the chunks
are then published as one `.npz`. `load` checks a finished file against the keys and shapes a task
expects and names what is wrong (missing, cut short, another recipe's shape).
"""
from __future__ import annotations

import fcntl
import shutil
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np
from tqdm import tqdm  # plain text bars: no ipywidgets warning (and its machine path) in notebooks

from mctd.errors import ConfigError
from mctd.io import atomic_path, commit


def generate(final: Path, episodes: int, seed: int, keys: dict, make_env: Callable,
             episode: Callable, chunk_episodes: int = 50, progress: bool = True) -> Path:
    """Write `episodes` episodes to `final` unless it exists; return its path. Resumable.

    keys: stored array name -> dtype; make_env(): the data-collection env; episode(env, rng): one
    episode as a dict of arrays (leading axis = steps); chunk c draws from default_rng([seed, c]).
    Several processes may run this on one dataset at once (one per core): each claims free chunks,
    then one of them waits for the others' chunks and publishes the file.
    """
    final = Path(final)
    if final.exists():
        return final
    parts = final.with_suffix(".parts")
    parts.mkdir(parents=True, exist_ok=True)
    n_chunks = -(-episodes // chunk_episodes)
    env = []
    bar = tqdm(total=episodes, desc=final.name, disable=not progress, unit="ep")

    def write_chunk(c: int, wait: bool) -> None:
        """Roll out chunk c unless it exists or (wait=False) another process is writing it."""
        part = parts / f"{c:05d}.npz"
        count = min(chunk_episodes, episodes - c * chunk_episodes)
        try:
            claim = open(parts / f"{c:05d}.lock", "w")
        except FileNotFoundError:  # another process has just published the file
            return
        with claim:
            try:
                fcntl.flock(claim, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except BlockingIOError:
                return
            if part.exists() or final.exists():
                return
            if not env:
                env.append(make_env())
            rng = np.random.default_rng([seed, c])
            eps = [episode(env[0], rng) for _ in range(count)]
            tmp = atomic_path(part)
            with open(tmp, "wb") as f:
                np.savez(f, **{k: np.stack([e[k] for e in eps]).astype(dtype) for k, dtype in keys.items()})
            commit(tmp, part)
            bar.update(count)

    for c in range(n_chunks):  # free chunks first, skipping those another process holds
        write_chunk(c, wait=False)
    with open(final.with_suffix(".lock"), "w") as lock:  # then one publisher at a time
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not final.exists():
            for c in range(n_chunks):  # wait for chunks still being written (or left by a killed one)
                write_chunk(c, wait=True)
            chunks = [np.load(parts / f"{c:05d}.npz") for c in range(n_chunks)]
            tmp = atomic_path(final)
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **{k: np.concatenate([ch[k] for ch in chunks]) for k in keys})
            commit(tmp, final)
        shutil.rmtree(parts, ignore_errors=True)  # also the claims of a process that came too late
    bar.close()
    for e in env:
        e.close()
    return final


def load(path: Path, keys: dict, feature_dims: dict | None = None, shape: tuple | None = None,
         how_to_make: str = "") -> dict[str, np.ndarray]:
    """Load and check an episode file: keys, dtypes, shared (episodes, length) leading axes.

    feature_dims: key -> required last-axis size; shape: the (episodes, length) the recipe promises.
    Raises ConfigError naming the problem for a missing, truncated or malformed file.
    """
    path = Path(path)
    if not path.exists():
        raise ConfigError(f"dataset file {path} does not exist; {how_to_make or 'generate it first'}")
    try:
        with np.load(path) as f:
            data = {k: f[k] for k in f.files}
    except (zipfile.BadZipFile, EOFError, ValueError, OSError) as e:
        raise ConfigError(f"dataset file {path} is truncated or not an .npz ({e}); delete it and regenerate") from None
    missing = sorted(set(keys) - set(data))
    if missing:
        raise ConfigError(f"dataset file {path} lacks keys {missing}; it has {sorted(data)}")
    obs = data["observations"]
    for k, dim in (feature_dims or {}).items():
        if data[k].ndim != 3 or data[k].shape[-1] != dim:
            raise ConfigError(f"dataset {path}: {k} have shape {data[k].shape}, expected (episodes, length, {dim})")
    for k, dtype in keys.items():
        if data[k].dtype != dtype:
            raise ConfigError(f"dataset {path}: {k} has dtype {data[k].dtype}, expected {np.dtype(dtype)}")
        if data[k].shape[:2] != obs.shape[:2]:
            raise ConfigError(f"dataset {path}: {k} has shape {data[k].shape}, expected {obs.shape[:2]} leading")
    if shape is not None and obs.shape[:2] != tuple(shape):
        raise ConfigError(f"dataset {path}: shape {obs.shape[:2]} does not match its recipe {tuple(shape)}")
    return data
