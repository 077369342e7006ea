"""Train (or resume) the directional ant expert: SAC on OGBench's `online-ant-xy-v0` (issue 38).

The env: OGBench's `online-ant-v0` (the ant's state without x, y) wrapped in its GymXYWrapper:
a random unit direction, resampled every `resample_interval` steps, is appended to the observation
and the reward is the xy displacement along it. The loop is OGBench's `main_sac.py`: uniformly
random actions for `seed_steps`, then the actor's samples; one update per env step once the replay
holds `seed_steps` transitions.

Resumable: at the first episode end after every `checkpoint_every` steps (and when `minutes` run
out) the run writes, atomically, its networks, optimiser, temperature, replay buffer, step and
every random state (torch, numpy's global state the wrapper draws directions from, the env's own
generator), so a killed run resumes from its last checkpoint and continues as it would have.
The actor alone goes to `actor.safetensors` (`export_expert` writes it as float16 with the config
and log, to commit): the dataset generator needs nothing else.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import gymnasium
import numpy as np
import torch

from mctd.errors import ConfigError
from mctd.expert.sac import SAC, SACConfig
from mctd.io import atomic_path, commit, write_json

STATE = "train_state.pt"
CONFIG = "config.json"
LOG = "train_log.jsonl"
ACTOR = "actor.safetensors"


def make_env(resample_interval: int = 100, episode_steps: int = 1000):
    """OGBench's `online-ant-xy-v0` (its data_gen_scripts' make_online_env, without the monitor)."""
    import ogbench.online_locomotion  # noqa: F401  (registers online-ant-v0)
    from ogbench.online_locomotion.wrappers import GymXYWrapper

    return GymXYWrapper(gymnasium.make("online-ant-v0", max_episode_steps=episode_steps),
                        resample_interval=resample_interval)


class Replay:
    """A fixed-size ring of transitions, saved and restored with the run."""

    KEYS = ("observations", "actions", "rewards", "masks", "next_observations")

    def __init__(self, size: int, obs_dim: int, action_dim: int):
        dims = dict(observations=obs_dim, actions=action_dim, rewards=0, masks=0, next_observations=obs_dim)
        self.data = {k: np.zeros((size, d) if d else (size,), np.float32) for k, d in dims.items()}
        self.size, self.count, self.pointer = size, 0, 0

    def add(self, **transition) -> None:
        for k in self.KEYS:
            self.data[k][self.pointer] = transition[k]
        self.pointer = (self.pointer + 1) % self.size
        self.count = min(self.count + 1, self.size)

    def sample(self, batch: int, rng: np.random.Generator) -> dict[str, torch.Tensor]:
        idx = rng.integers(0, self.count, batch)
        return {k: torch.from_numpy(v[idx]) for k, v in self.data.items()}

    def state(self) -> dict:
        return dict(count=self.count, pointer=self.pointer,
                    data={k: torch.from_numpy(v[: self.count].copy()) for k, v in self.data.items()})

    def load(self, state: dict) -> None:
        self.count, self.pointer = state["count"], state["pointer"]
        for k, v in state["data"].items():
            self.data[k][: self.count] = v.numpy()


def _save(out: Path, agent: SAC, replay: Replay, step: int, episode: int, rngs: dict, seconds: float) -> None:
    tmp = atomic_path(out / STATE)
    try:
        torch.save(dict(model=agent.state_dict(), optimizer=agent.optimizer.state_dict(), replay=replay.state(),
                        step=step, episode=episode, rngs=rngs, seconds=seconds), tmp)
        commit(tmp, out / STATE)
    finally:
        if tmp.exists():
            tmp.unlink()
    from safetensors.torch import save_file

    tmp = atomic_path(out / ACTOR)
    try:
        save_file({k: v.contiguous() for k, v in agent.actor.state_dict().items()}, str(tmp))
        commit(tmp, out / ACTOR)
    finally:
        if tmp.exists():
            tmp.unlink()


def _rngs(env, sample_rng: np.random.Generator, torch_rng: torch.Generator) -> dict:
    return dict(numpy_global=np.random.get_state(), env=env.unwrapped.np_random.bit_generator.state,
                sample=sample_rng.bit_generator.state, torch=torch_rng.get_state(),
                action_space=env.action_space.np_random.bit_generator.state)


def train_expert(out: Path, config: SACConfig | None = None, minutes: float | None = None,
                 stop_at: int | None = None, checkpoint_every: int = 10_000, log_every: int = 5_000,
                 progress: bool = True) -> dict:
    """Train into `out` (resuming what is there); return the run's config.json contents.

    Stops (resumably, with a checkpoint) at the first episode end after `minutes` or at or after
    step `stop_at`, else at `config.train_steps`."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config = config or SACConfig()
    recipe = json.loads(json.dumps(config.to_dict()))
    saved = json.loads((out / CONFIG).read_text()) if (out / CONFIG).exists() else None
    if saved and saved["sac"] != recipe:
        raise ConfigError(f"{out} holds an expert trained with another recipe ({saved['sac']}); "
                          f"train into another folder")
    torch.set_num_threads(1)
    env = make_env(config.resample_interval, config.episode_steps)
    obs_dim, action_dim = env.observation_space.shape[0], env.action_space.shape[0]
    torch.manual_seed(config.seed)  # the networks' initial weights
    agent = SAC(obs_dim, action_dim, config)
    replay = Replay(min(config.replay_size, config.train_steps), obs_dim, action_dim)
    torch_rng, sample_rng = torch.Generator().manual_seed(config.seed), np.random.default_rng(config.seed)
    run = dict(step=0, episode=0, seconds=0.0)
    if (out / STATE).exists():
        state = torch.load(out / STATE, weights_only=False)
        agent.load_state_dict(state["model"])
        agent.optimizer.load_state_dict(state["optimizer"])
        replay.load(state["replay"])
        run = dict(step=state["step"], episode=state["episode"], seconds=state["seconds"])
        r = state["rngs"]
        np.random.set_state(r["numpy_global"])  # the wrapper's directions (drawn after make_env's reset)
        env.unwrapped.np_random.bit_generator.state = r["env"]
        env.action_space.np_random.bit_generator.state = r["action_space"]
        sample_rng.bit_generator.state = r["sample"]
        torch_rng.set_state(r["torch"])
        _truncate_log(out, run["step"])  # entries logged after the checkpoint are logged again
        obs, _ = env.reset()
    else:
        np.random.seed(config.seed)
        env.action_space.seed(config.seed)
        obs, _ = env.reset(seed=config.seed)

    def checkpoint():
        run["seconds"] = time.perf_counter() - t0
        _save(out, agent, replay, run["step"], run["episode"], _rngs(env, sample_rng, torch_rng), run["seconds"])
        write_json(out / CONFIG, dict(sac=recipe, env="online-ant-xy-v0", obs_dim=obs_dim, action_dim=action_dim,
                                      step=run["step"], episode=run["episode"], train_seconds=round(run["seconds"], 1)))

    t0 = time.perf_counter() - run["seconds"]
    deadline = None if minutes is None else time.perf_counter() + 60 * minutes
    next_checkpoint = (run["step"] // checkpoint_every + 1) * checkpoint_every
    info, returns, episode_return = {}, [], 0.0
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=config.train_steps, initial=run["step"], desc=f"ant expert (SAC) -> {out}")
    while run["step"] < config.train_steps:
        step = run["step"]
        action = env.action_space.sample() if step < config.seed_steps else agent.act(obs, torch_rng)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        replay.add(observations=obs, actions=action, rewards=reward, masks=float(not terminated),
                   next_observations=next_obs)
        obs, run["step"], episode_return = next_obs, step + 1, episode_return + reward
        if replay.count >= config.seed_steps:
            info = agent.update(replay.sample(config.batch_size, sample_rng), torch_rng)
        if bar is not None:
            bar.update(1)
        if run["step"] % log_every == 0:
            _log(out, dict(step=run["step"], episode=run["episode"], seconds=round(time.perf_counter() - t0, 1),
                           mean_return_10=float(np.mean(returns[-10:])) if returns else None, **info))
        if run["step"] >= config.train_steps:
            checkpoint()
        elif terminated or truncated:
            returns.append(episode_return)
            run["episode"], episode_return = run["episode"] + 1, 0.0
            stop = (deadline is not None and time.perf_counter() > deadline) or (
                stop_at is not None and run["step"] >= stop_at)
            if run["step"] >= next_checkpoint or stop:
                checkpoint()
                next_checkpoint = (run["step"] // checkpoint_every + 1) * checkpoint_every
            if stop:
                break
            obs, _ = env.reset()
    if bar is not None:
        bar.close()
    env.close()
    if not (out / CONFIG).exists() or json.loads((out / CONFIG).read_text())["step"] != run["step"]:
        checkpoint()  # a run stopped before its first episode ended
    return json.loads((out / CONFIG).read_text())


def export_expert(source: Path, dest: Path) -> Path:
    """What the dataset generator needs of a trained expert, to commit: its config.json, train log
    and actor as float16 (never the optimiser or the replay); written atomically into `dest`."""
    from safetensors.torch import load_file, save_file

    source, dest = Path(source), Path(dest)
    if not (source / ACTOR).exists() or not (source / CONFIG).exists():
        raise ConfigError(f"{source} holds no trained expert ({ACTOR} and {CONFIG}); train one with "
                          f"`python -m mctd expert --out {source}`")
    dest.mkdir(parents=True, exist_ok=True)
    for name in (n for n in (CONFIG, LOG) if (source / n).exists()):
        tmp = atomic_path(dest / name)
        tmp.write_bytes((source / name).read_bytes())
        commit(tmp, dest / name)
    tmp = atomic_path(dest / ACTOR)
    try:
        save_file({k: v.half().contiguous() for k, v in load_file(str(source / ACTOR)).items()}, str(tmp))
        commit(tmp, dest / ACTOR)
    finally:
        tmp.unlink(missing_ok=True)
    return dest


def _truncate_log(out: Path, step: int) -> None:
    if (out / LOG).exists():
        keep = [line for line in (out / LOG).read_text().splitlines() if json.loads(line)["step"] <= step]
        (out / LOG).write_text("".join(line + "\n" for line in keep))


def _log(out: Path, entry: dict) -> None:
    with open(out / LOG, "a") as f:
        f.write(json.dumps(entry) + "\n")
