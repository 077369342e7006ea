"""The visual maze's perception models of one maze, in one folder, and their recipes.

`<root>/visual_<recipe>/pointmaze-<maze>/` (committed: checkpoints/visual_cpu/) holds `vae/` (the
frame VAE, `training.py`), `estimator/` (z -> (x, y)) and `inverse_dynamics/` (the performer), each
a `model.safetensors` (float16) and a `config.json` that records how it was fitted and what it
measured on the held-out split. The readouts are fitted on latents of that VAE
(`mctd.tasks.visual_data`), the VAE frozen (paper). A recipe, params/visual/<recipe>.yaml, sets
the three models' configurations and the episodes they learn from (`read_recipe`).
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

import yaml

from mctd.config import PARAMS_DIR, build, visual_recipe_names
from mctd.diffusion import checkpoint
from mctd.errors import ConfigError, choice
from mctd.visual.readouts import InverseDynamics, PositionEstimator, Standardised, fit
from mctd.visual.training import VAETrainConfig, load_vae
from mctd.visual.vae import VAEConfig

CHECKPOINTS = Path(__file__).resolve().parents[2] / "checkpoints"
VISUAL_MAZES = ("medium", "large")  # the paper's Table 3
RECIPE_SECTIONS = ("vae", "vae_train", "readouts", "data")
KINDS = {"estimator": "position estimator", "inverse_dynamics": "inverse dynamics"}
# What the planner, the readouts and the performer see of a frame: "sample", z = mu + sigma eps drawn once
# per frame (paper), or "mean", z = mu (docs/visual-maze.md: where the VAE's posterior keeps the
# prior's noise in some dimensions, sampled latents of neighbouring frames differ by that noise).
ENCODINGS = ("sample", "mean")


@dataclass
class ReadoutConfig:
    stride: int = 5            # env steps between the inverse dynamics' latents: the plans' frame stride (cpu presets: 5)
    hidden: tuple[int, ...] = (256, 256)
    steps: int = 20_000        # Adam steps per MLP (batch 256, lr 1e-3: `readouts.fit`)
    samples: int = 200_000     # training pairs drawn from the train split (of ~1M frames)
    seed: int = 0
    encoding: str = "sample"   # the latents they are fitted on and the planner plans: ENCODINGS

    def __post_init__(self):
        if self.encoding not in ENCODINGS:
            raise choice("latent encoding", self.encoding, ENCODINGS)


def models_root(recipe: str = "cpu", root: Path | None = None) -> Path:
    """The folder of recipe `recipe`'s models of every maze: `<root>/visual_<recipe>` (root: checkpoints/)."""
    return Path(root or CHECKPOINTS) / f"visual_{recipe}"


def maze_dir(maze: str, root: Path | None = None) -> Path:
    """One maze's models in a recipe's folder `root` (default: the committed cpu recipe's)."""
    if maze not in VISUAL_MAZES:
        raise choice("visual maze", maze, VISUAL_MAZES)
    return Path(root or models_root()) / f"pointmaze-{maze}"


def read_recipe(name: str) -> tuple[VAEConfig, VAETrainConfig, ReadoutConfig, int | None]:
    """(VAE, VAE training, readouts, navigate episodes (None: OGBench's)) of params/visual/<name>.yaml."""
    if name not in visual_recipe_names():
        raise choice("visual recipe", name, visual_recipe_names())
    raw = yaml.safe_load((PARAMS_DIR / "visual" / f"{name}.yaml").read_text()) or {}
    for section in raw:
        if section not in RECIPE_SECTIONS:
            raise choice(f"section of visual recipe {name!r}:", section, RECIPE_SECTIONS)
    data = raw.get("data") or {}
    for key in data:
        if key != "episodes":
            raise choice(f"data key of visual recipe {name!r}:", key, ("episodes",))
    vae = build(VAEConfig, "vae", raw.get("vae"))
    readouts = build(ReadoutConfig, "readouts", raw.get("readouts"))
    for cfg, key in ((vae, "channels"), (readouts, "hidden")):
        if key in cfg:
            cfg[key] = tuple(cfg[key])
    return (VAEConfig(**vae), VAETrainConfig(**build(VAETrainConfig, "vae_train", raw.get("vae_train"))),
            ReadoutConfig(**readouts), None if data.get("episodes") is None else int(data["episodes"]))


def dynamics_pairs(z: np.ndarray, actions: np.ndarray, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """Inverse-dynamics inputs (z_{t-s}, z_t, z_{t+s}) and targets, the mean action over env steps
    [t, t + s), along every episode (E, T, .): held for s steps it moves the point as the data did
    (the env moves qpos by 0.2 x action a step). Dense (s = 1): the paper's a_t = f(z_{t-1}, z_t, z_{t+1})."""
    if stride < 1:
        raise ConfigError(f"stride must be >= 1, got {stride}")
    csum = np.concatenate([np.zeros_like(actions[:, :1]), np.cumsum(actions, axis=1)], axis=1)
    steps = z.shape[1] - stride
    mean_action = (csum[:, stride:stride + steps] - csum[:, :steps]) / stride
    x = np.stack([InverseDynamics.triples(e, stride) for e in z])
    return x.reshape(-1, x.shape[-1]), mean_action.reshape(-1, actions.shape[-1])


def position_error(estimator: PositionEstimator, z: np.ndarray, positions: np.ndarray) -> dict:
    """Euclidean error (env units) of the estimator on latents (..., latent) against true positions."""
    with torch.no_grad():
        est = estimator(torch.as_tensor(z.reshape(-1, z.shape[-1]), dtype=torch.float32)).numpy()
    err = np.linalg.norm(est - positions.reshape(-1, 2), axis=-1)
    return dict(mean=float(err.mean()), median=float(np.median(err)), p95=float(np.percentile(err, 95)),
                max=float(err.max()))


def action_error(dynamics: InverseDynamics, x: np.ndarray, y: np.ndarray) -> dict:
    with torch.no_grad():
        pred = dynamics(torch.as_tensor(x, dtype=torch.float32)).clamp(-1, 1).numpy()
    err = np.linalg.norm(pred - y, axis=-1)
    return dict(mean=float(err.mean()), median=float(np.median(err)), target_norm=float(np.linalg.norm(y, axis=-1).mean()))


def _subsample(rng, x, y, n):
    idx = rng.choice(len(x), size=min(n, len(x)), replace=False)
    return x[idx], y[idx]


def _save(model: Standardised, directory: Path, config: dict) -> None:
    checkpoint.save(directory, model, config)
    checkpoint.convert_weights(directory, "float16")


def fit_readouts(train: dict, val: dict, out: Path, vae_id: str, maze: str, config: ReadoutConfig | None = None) -> dict:
    """Fit the position estimator and the inverse dynamics on latents of the VAE `vae_id` (`train`:
    {"z", "positions", "actions"}, each (E, T, .), `mctd.tasks.visual_data.load_or_encode`), measure
    them on `val` and write both into `out`/estimator and `out`/inverse_dynamics; return the measures."""
    cfg, out = config or ReadoutConfig(), Path(out)
    rng = np.random.default_rng(cfg.seed)
    torch.set_num_threads(1)
    report = {}
    latent = train["z"].shape[-1]
    for name, model, pairs in (
            ("estimator", PositionEstimator(latent, cfg.hidden),
             lambda d: (d["z"].reshape(-1, latent), d["positions"].reshape(-1, 2))),
            ("inverse_dynamics", InverseDynamics(latent, train["actions"].shape[-1], cfg.hidden),
             lambda d: dynamics_pairs(d["z"], d["actions"], cfg.stride))):
        t0 = time.perf_counter()
        losses = fit(model, *_subsample(rng, *pairs(train), cfg.samples), steps=cfg.steps, seed=cfg.seed)
        model.eval()
        held_out = (position_error(model, val["z"], val["positions"]) if name == "estimator"
                    else action_error(model, *pairs(val)))
        report[name] = dict(held_out=held_out, fit_seconds=round(time.perf_counter() - t0, 1), final_loss=losses[-1])
        _save(model, out / name, dict(kind=KINDS[name], maze=maze, readout=asdict(cfg), vae=vae_id, latent=int(latent),
                                      **report[name]))
    return report


def load_readout(directory: Path, name: str) -> tuple[Standardised, dict]:
    """The fitted estimator or inverse dynamics in `directory`/`name` (eval mode) and its config."""
    if name not in KINDS:
        raise choice("readout", name, KINDS)
    config = checkpoint.read_config(Path(directory) / name, keys=())
    if config.get("kind") != KINDS[name]:
        raise ConfigError(f"{directory}/{name} is not a {KINDS[name]} checkpoint (kind {config.get('kind')!r})")
    hidden = tuple(config["readout"]["hidden"])
    model = (PositionEstimator(config["latent"], hidden) if name == "estimator"
             else InverseDynamics(config["latent"], 2, hidden))
    model.load_state_dict({k: v.float() for k, v in checkpoint.read_weights(Path(directory) / name).items()})
    return model.eval().requires_grad_(False), config


@dataclass
class VisualModels:
    """One maze's VAE, position estimator and inverse dynamics, loaded together."""
    vae: torch.nn.Module
    estimator: PositionEstimator
    dynamics: InverseDynamics
    stride: int
    directory: Path
    encoding: str = "sample"   # the latents the readouts were fitted on (ReadoutConfig.encoding)

    @classmethod
    def load(cls, maze: str, root: Path | None = None) -> "VisualModels":
        directory = maze_dir(maze, root)
        recipe = f" --recipe {folder_recipe(directory)}"
        if not (directory / "vae" / "config.json").exists():
            raise ConfigError(f"no visual models for pointmaze-{maze} in {directory}: train them with "
                              f"`python -m mctd vae --maze {maze}{recipe} --out DIR --export {directory / 'vae'}` and "
                              f"`python -m mctd readouts --maze {maze}{recipe} --models {directory}`")
        vae, _ = load_vae(directory / "vae")
        estimator, _ = load_readout(directory, "estimator")
        dynamics, dcfg = load_readout(directory, "inverse_dynamics")
        stale = readouts_stale(directory)
        if stale:
            raise ConfigError(f"{directory}: {stale}; refit them (`python -m mctd readouts --maze {maze}{recipe} "
                              f"--models {directory}`)")
        return cls(vae, estimator, dynamics, int(dcfg["readout"]["stride"]), directory, fitted_encoding(dcfg))


def folder_recipe(directory: Path) -> str:
    """The recipe whose models a maze folder `<root>/visual_<recipe>/pointmaze-<maze>` holds ("cpu" if
    the folder is not named so)."""
    name = Path(directory).parent.name
    return name.removeprefix("visual_") if name.startswith("visual_") else "cpu"


def fitted_encoding(config: dict) -> str:
    """The latent encoding a readout's config says it was fitted on (configs before the key: sampled)."""
    encoding = config["readout"].get("encoding", "sample")
    if encoding not in ENCODINGS:
        raise choice("latent encoding", encoding, ENCODINGS)
    return encoding


def readouts_stale(directory: Path, encoding: str | None = None) -> str | None:
    """Why the readouts in `directory` do not belong to its VAE (fitted on another VAE's latents, or
    missing) or to each other or, given, to the latent `encoding` a recipe asks for; else None."""
    vae = checkpoint.weights_id(Path(directory) / "vae")
    encodings = set()
    for name in KINDS:
        path = Path(directory) / name / "config.json"
        if not path.exists():
            return f"no {name} fitted"
        config = checkpoint.read_config(Path(directory) / name, keys=())
        if config.get("vae") != vae:
            return f"the {name} was fitted on the latents of VAE {config.get('vae')}, not of its VAE {vae}"
        encodings.add(fitted_encoding(config))
    if len(encodings) > 1:
        return f"the readouts were fitted on different latents ({', '.join(sorted(encodings))})"
    if encoding is not None and encodings != {encoding}:
        return f"the readouts were fitted on {encodings.pop()!r} latents, the recipe asks for {encoding!r}"
    return None
