"""How good the ant expert is (issue 38, before any data is generated from it).

`expert_policy`: the trained expert as the function the ant-maze data generator calls.
`direction_speed`: the expert, acting on its mean action, in fresh `online-ant-xy-v0` episodes:
the xy displacement along the commanded direction per env step (the reward it was trained on), as
a mean over episodes and steps, and the share of episodes in which the ant fell (terminated).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from mctd.expert.sac import SAC, SACConfig
from mctd.expert.training import ACTOR, CONFIG, make_env


def load_actor(directory: Path) -> SAC:
    """The expert in `directory` (its config.json and actor.safetensors), actor weights only."""
    from safetensors.torch import load_file

    cfg = json.loads((Path(directory) / CONFIG).read_text())
    recipe = SACConfig(**dict(cfg["sac"], hidden=tuple(cfg["sac"]["hidden"])))
    agent = SAC(cfg["obs_dim"], cfg["action_dim"], recipe)
    agent.actor.load_state_dict({k: v.float() for k, v in load_file(str(Path(directory) / ACTOR)).items()})
    return agent.eval()


def expert_policy(directory: Path):
    """(the expert's deterministic policy: its 29-D input (ant state without x, y + direction) ->
    mean action, its weights' identity: the first 12 hex digits of actor.safetensors' SHA-256)."""
    import hashlib

    agent = load_actor(directory)
    weights = hashlib.sha256((Path(directory) / ACTOR).read_bytes()).hexdigest()[:12]
    return (lambda x: agent.act(x, deterministic=True)), weights


def direction_speed(agent: SAC, episodes: int = 5, seed: int = 1000, steps: int | None = None) -> dict:
    """Mean displacement along the commanded direction per env step, over `episodes` episodes
    (seeded; directions resampled as in training), and the fraction of episodes that fell."""
    cfg = agent.config
    env = make_env(cfg.resample_interval, steps or cfg.episode_steps)
    state = np.random.get_state()
    np.random.seed(seed)  # the wrapper draws its directions from numpy's global generator
    per_episode, fell = [], 0
    try:
        for e in range(episodes):
            obs, _ = env.reset(seed=seed + e)
            rewards, done = [], False
            while not done:
                obs, reward, terminated, truncated, _ = env.step(agent.act(obs, deterministic=True))
                rewards.append(reward)
                done = terminated or truncated
            fell += bool(terminated)
            per_episode.append(float(np.mean(rewards)))
    finally:
        np.random.set_state(state)
        env.close()
    return dict(speed_per_step=float(np.mean(per_episode)), speed_per_episode=per_episode,
                fell=fell / episodes, episodes=episodes)
