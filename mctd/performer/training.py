"""Train (or resume) a DQL performer, the cubes' on play data or the ant's on navigate data; save
and load its checkpoint.

A checkpoint directory holds `model.safetensors` (actor and target critics, what acting uses),
`config.json` (`kind`, the DQL config, the data recipe, the training settings, step) and, while
training, `train_state.pt` (weights, optimiser, RNG states) so a killed run resumes exactly.
"""
from __future__ import annotations

import copy
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch
import yaml

from mctd.config import PARAMS_DIR, build, performer_recipe_names
from mctd.diffusion import checkpoint
from mctd.errors import ConfigError, choice
from mctd.io import StepCadence, trim_log
from mctd.performer.dql import DQLConfig, DQLPolicy
from mctd.performer.ant_goals import AntGoalTransitions
from mctd.performer.goal_data import GoalTransitions
from mctd.tasks import antmaze_data, cube_data

KIND = "cube performer"
ANT_KIND = "ant performer"


@dataclass
class PerformerTrainConfig:
    steps: int = 200_000           # gradient steps (authors: 200k single, 2M multi-cube)
    batch_size: int = 256          # authors: 256
    lr: float = 3e-4               # actor and critics (authors: 3e-4, effectively constant)
    gamma: float = 0.99
    tau: float = 0.005             # Polyak rate of the target critics
    grad_clip: float = 7.0
    checkpoint_every: int = 2000
    log_every: int = 500
    seed: int = 0
    threads: int = 1


RECIPES_DIR = PARAMS_DIR / "performers"  # one YAML file a recipe: sections dql, train, data


def read_recipe(name: str) -> tuple[DQLConfig, PerformerTrainConfig, str, int | None]:
    """(DQL config, training config, dataset size, episodes (None: the size's)) of recipe `name`,
    params/performers/<name>.yaml: `dql` and `train` set fields of DQLConfig and
    PerformerTrainConfig (the rest keep their defaults), `data` the play data's size and episodes."""
    if name not in performer_recipe_names():
        raise choice("performer recipe", name, performer_recipe_names())
    raw = yaml.safe_load((RECIPES_DIR / f"{name}.yaml").read_text()) or {}
    for section in raw:
        if section not in ("dql", "train", "data"):
            raise choice(f"section of performer recipe {name!r}:", section, ("dql", "train", "data"))
    data = raw.get("data") or {}
    for key in data:
        if key not in ("size", "episodes"):
            raise choice(f"data key of performer recipe {name!r}:", key, ("size", "episodes"))
    return (DQLConfig(**build(DQLConfig, "dql", raw.get("dql"))),
            PerformerTrainConfig(**build(PerformerTrainConfig, "train", raw.get("train"))),
            str(data.get("size", "cpu")), None if data.get("episodes") is None else int(data["episodes"]))


def train_performer(recipe_name: str, cubes: str, out_dir: Path, dataset_root: Path | None = None,
                    episodes: int | None = None, max_steps: int | None = None, time_limit: float | None = None,
                    progress: bool = True, episode_length: int = cube_data.EPISODE_LENGTH) -> dict:
    """Train (or resume) the `recipe_name` cube performer on `cubes`' play data into `out_dir`.

    episodes / episode_length: another dataset size than the recipe's; max_steps / time_limit stop
    early (resumably: the run goes on exactly where it stopped)."""
    dql_cfg, cfg, size, recipe_episodes = read_recipe(recipe_name)
    rec = cube_data.recipe(cubes, size, episodes=episodes if episodes is not None else recipe_episodes,
                           episode_length=episode_length)
    data = cube_data.load_or_generate(rec, dataset_root, progress=progress)
    return train_dql(GoalTransitions(data["observations"], data["actions"]), dql_cfg, cfg, out_dir,
                     dict(kind=KIND, recipe=recipe_name, data=rec), max_steps, time_limit, progress)


def train_ant_performer(recipe_name: str, maze: str, expert, out_dir: Path, dataset_root: Path | None = None,
                        episodes: int | None = None, max_steps: int | None = None, time_limit: float | None = None,
                        progress: bool = True, episode_length: int | None = None) -> dict:
    """Train (or resume) the `recipe_name` ant performer on `maze`'s navigate data into `out_dir`;
    `expert` (policy, weights id) (`mctd.expert.evaluation.expert_policy`) generates that data first
    if it is missing. episodes / episode_length: another size than the recipe's (None: OGBench's)."""
    dql_cfg, cfg, _, recipe_episodes = read_recipe(recipe_name)
    policy, weights = expert
    rec = antmaze_data.recipe(maze, weights, episodes if episodes is not None else recipe_episodes, episode_length)
    data = antmaze_data.load(antmaze_data.generate(rec, policy, dataset_root, progress=progress), rec)
    return train_dql(AntGoalTransitions(data["observations"], data["actions"]), dql_cfg, cfg, out_dir,
                     dict(kind=ANT_KIND, recipe=recipe_name, data=rec), max_steps, time_limit, progress)


def train_dql(samples, dql_cfg: DQLConfig, cfg: PerformerTrainConfig, out_dir: Path, config: dict,
              max_steps: int | None = None, time_limit: float | None = None, progress: bool = True) -> dict:
    """Train (or resume) a DQL performer on `samples` (a relabelled-transition sampler with
    `state_dim`, `action_dim` and `sample(rng, batch)`) into `out_dir`; `config` (kind, recipe, data)
    is written with the checkpoint, and a resume state of another DQL config or data is refused."""
    dql_cfg = replace(dql_cfg, state_dim=samples.state_dim, action_dim=samples.action_dim)  # the data's sizes
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    policy = DQLPolicy(dql_cfg)
    target = copy.deepcopy(policy.critics).requires_grad_(False)
    opt_actor = torch.optim.Adam(policy.actor.parameters(), lr=cfg.lr)
    opt_critic = torch.optim.Adam(policy.critics.parameters(), lr=cfg.lr)
    gen = torch.Generator().manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    config = dict(config, dql=dql_cfg.to_dict(), train=asdict(cfg), step=0)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    state_path, step, elapsed = out_dir / "train_state.pt", 0, 0.0
    parts = dict(policy=policy, target=target, opt_actor=opt_actor, opt_critic=opt_critic)
    if state_path.exists():
        step, elapsed = checkpoint.load_resume_state(state_path, parts, gen, rng, ("dql", "data"), config,
                                                     "performer or dataset")
    stop = min(cfg.steps, max_steps) if max_steps is not None else cfg.steps
    trim_log(out_dir / "train_log.jsonl", step)

    def save():
        config.update(step=step, train_seconds=round(elapsed, 1))
        acting = copy.deepcopy(policy)
        acting.critics.load_state_dict(target.state_dict())   # acting ranks with the target critics (authors)
        checkpoint.save(out_dir, acting, config)
        checkpoint.save_resume_state(state_path, parts, gen, rng, step, elapsed, config)

    cadence = StepCadence(out_dir, cfg.log_every, cfg.checkpoint_every, stop, save, time_limit, progress)
    while step < stop:
        t0 = time.perf_counter()
        b = {k: torch.from_numpy(v) for k, v in samples.sample(rng, cfg.batch_size).items()}
        with torch.no_grad():   # TD target: r + gamma (1 - done) Q'_k(s', a'), a' from the actor, per member
            nxt = policy.actor.sample(b["next_state"], gen)
            y = b["reward"][:, None] + cfg.gamma * (1 - b["done"][:, None]) * target(b["next_state"], nxt)
        critic_loss = ((policy.critics(b["state"], b["action"]) - y) ** 2).mean()
        opt_critic.zero_grad(set_to_none=True)
        critic_loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.critics.parameters(), cfg.grad_clip)
        opt_critic.step()
        actor_loss = policy.actor.loss(b["action"], b["state"], gen)
        opt_actor.zero_grad(set_to_none=True)
        actor_loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.actor.parameters(), cfg.grad_clip)
        opt_actor.step()
        with torch.no_grad():
            for pt, p in zip(target.parameters(), policy.critics.parameters()):
                pt.lerp_(p, cfg.tau)
        step += 1
        elapsed += time.perf_counter() - t0
        if cadence.done(step, elapsed, actor_loss=actor_loss.item(), critic_loss=critic_loss.item()):
            break
    if not (out_dir / "model.safetensors").exists():
        save()
    return config


def load_performer(directory: Path, kind: str = KIND) -> tuple[DQLPolicy, dict]:
    """A trained performer of `kind` (KIND, ANT_KIND) and its config; a ConfigError for a checkpoint
    of anything else."""
    config = checkpoint.read_config(directory, keys=())
    if config.get("kind") != kind:
        raise ConfigError(f"{directory} is not a {kind} checkpoint (kind {config.get('kind')!r}; "
                          f"a planner's denoiser? train one with `python -m mctd performer`)")
    policy = DQLPolicy(DQLConfig(**config["dql"]))
    policy.load_state_dict({k: v.float() for k, v in checkpoint.read_weights(directory).items()})
    return policy.eval(), config


PERFORMERS_DIR = Path(__file__).resolve().parents[2] / "checkpoints"


def performer_dir(recipe_name: str, cubes: str, root: Path | None = None) -> Path:
    """`<root>/performer_<recipe>/cube-<cubes>` (root: the committed checkpoints/)."""
    return Path(root or PERFORMERS_DIR) / f"performer_{recipe_name}" / f"cube-{cubes}"


def ant_performer_dir(recipe_name: str, maze: str, root: Path | None = None) -> Path:
    """`<root>/performer_<recipe>/antmaze-<maze>` (root: the committed checkpoints/)."""
    return Path(root or PERFORMERS_DIR) / f"performer_{recipe_name}" / f"antmaze-{maze}"


def get_ant_performer(recipe_name: str, maze: str, expert, root: Path | None = None, train_if_missing: bool = False,
                      dataset_root: Path | None = None) -> tuple[DQLPolicy, dict]:
    """The `recipe_name` ant performer of `maze` (trained first, on `expert`'s navigate data, if
    missing and allowed; `expert`: a callable returning (policy, weights id), called only then)."""
    directory = ant_performer_dir(recipe_name, maze, root)
    return _trained(recipe_name, directory, f"antmaze-{maze}", f"--ant {maze} --expert checkpoints/ant_expert",
                    train_if_missing and (lambda: train_ant_performer(recipe_name, maze, expert(), directory,
                                                                      dataset_root, progress=False)), ANT_KIND)


def _trained(recipe_name: str, directory: Path, name: str, flags: str, train, kind: str) -> tuple[DQLPolicy, dict]:
    """The performer in `directory` (of recipe `recipe_name`, for `name`), made by `train()` first if
    missing; `train` False: a missing one is a ConfigError naming the `performer` command (`flags`)."""
    if recipe_name not in performer_recipe_names():
        raise choice("performer recipe", recipe_name, performer_recipe_names())
    if not (directory / "config.json").exists():
        if not train:
            raise ConfigError(f"no {recipe_name!r} performer for {name} at {directory}; train it with "
                              f"`python -m mctd performer --recipe {recipe_name} {flags} --out {directory}`")
        train()
    return load_performer(directory, kind)


def has_performer(recipe_name: str, cubes: str, root: Path | None = None) -> bool:
    return (performer_dir(recipe_name, cubes, root) / "config.json").exists()


def get_performer(recipe_name: str, cubes: str, root: Path | None = None, train_if_missing: bool = False,
                  dataset_root: Path | None = None) -> tuple[DQLPolicy, dict]:
    """The `recipe_name` performer trained on `cubes`' play data (trained first if missing and allowed)."""
    directory = performer_dir(recipe_name, cubes, root)
    return _trained(recipe_name, directory, f"cube-{cubes}", f"--cubes {cubes}",
                    train_if_missing and (lambda: train_performer(recipe_name, cubes, directory, dataset_root,
                                                                  progress=False)), KIND)
