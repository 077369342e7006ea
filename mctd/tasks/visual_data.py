"""The visual maze's offline data as latents (paper appendix "Visual Pointmaze", Dataset Generation).

Every frame of the point maze's navigate dataset is rendered (the compositor, `visual_frames`) and
encoded by the committed VAE, z = mu + sigma eps sampled once per frame: the sampled z is what
every downstream model sees (paper; a recipe's `readouts.encoding: mean` stores z = mu instead,
`mctd.visual.models.ENCODINGS`). Only z is stored, E x T x 8 float32 (32 MB for a 1000 x 1001
dataset, where its frames would be 12 GB); positions and actions stay in the point dataset they
were rendered from. Each episode's eps is drawn from its own seeded generator, so an episode's
latents do not depend on how episodes are batched.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from mctd.diffusion.checkpoint import weights_id
from mctd.diffusion.windows import PlanWindows
from mctd.errors import ConfigError, choice
from mctd.io import atomic_path, commit
from mctd.tasks import pointmaze_data
from mctd.tasks.visual_frames import BallCompositor
from mctd.visual.models import ENCODINGS, maze_dir
from mctd.visual.training import load_vae

ENCODE_BATCH = 4096  # frames rendered and encoded at once (~50 MB of frames)


def latent_recipe(maze: str, vae_dir: Path, split: str = "train", seed: int = 0, episodes: int | None = None,
                  encoding: str = "sample") -> dict:
    """What one latent dataset is: the point dataset it renders (`episodes` None: OGBench's size), the
    VAE's weights and z's seed, or, encoding "mean", that z is mu (recipes of sampled latents predate
    the key and keep their form)."""
    if encoding not in ENCODINGS:
        raise choice("latent encoding", encoding, ENCODINGS)
    rec = dict(points=pointmaze_data.recipe(maze, episodes=episodes, split=split), vae=weights_id(vae_dir),
               seed=int(seed))
    return rec if encoding == "sample" else dict(rec, encoding=encoding)


def latents_path(rec: dict, root: Path | None = None) -> Path:
    points = pointmaze_data.dataset_path(rec["points"], root)
    z = f"z{rec['seed']}" if rec.get("encoding", "sample") == "sample" else "mean"
    return points.with_name(f"visual-{points.stem}-vae{rec['vae']}-{z}.npz")


def episode_generator(seed: int, episode: int) -> torch.Generator:
    return torch.Generator().manual_seed(seed * 1_000_003 + episode)


def encode_episodes(vae, renderer, positions: np.ndarray, seed: int, first_episode: int = 0,
                    progress: bool = False, encoding: str = "sample") -> np.ndarray:
    """Latents (E, T, latent) float32 of the frames at `positions` (E, T, 2): sampled, episode e's eps
    from `episode_generator(seed, first_episode + e)`, or their means (`encoding` "mean")."""
    if encoding not in ENCODINGS:
        raise choice("latent encoding", encoding, ENCODINGS)
    positions = np.asarray(positions, dtype=np.float64)
    episodes, steps = positions.shape[:2]
    out = np.zeros((episodes, steps, vae.config.latent), np.float32)
    per_batch = max(1, ENCODE_BATCH // steps)
    bar = range(0, episodes, per_batch)
    if progress:
        from tqdm import tqdm
        bar = tqdm(bar, desc="encoding frames", unit_scale=per_batch, unit="ep")
    with torch.no_grad():
        for e0 in bar:
            chunk = positions[e0:e0 + per_batch]
            frames = torch.from_numpy(renderer.render_batch(chunk.reshape(-1, 2)))
            mu, logvar = (v.view(len(chunk), steps, -1) for v in vae.encode(frames))
            for i in range(len(chunk)):
                if encoding == "mean":
                    out[e0 + i] = mu[i].numpy()
                    continue
                eps = torch.randn(mu.shape[1:], generator=episode_generator(seed, first_episode + e0 + i))
                out[e0 + i] = (mu[i] + (0.5 * logvar[i]).exp() * eps).numpy()
    return out


def load_or_encode(maze: str, vae_dir: Path, split: str = "train", seed: int = 0, root: Path | None = None,
                   progress: bool = True, episodes: int | None = None, encoding: str = "sample") -> dict[str, np.ndarray]:
    """{"z": (E, T, latent), "positions": (E, T, 2), "actions": (E, T, 2)} of the navigate dataset's
    `split` (z as `encoding` gives it); the latents are encoded (minutes) and cached on first use,
    written atomically."""
    rec = latent_recipe(maze, vae_dir, split, seed, episodes, encoding)
    points = pointmaze_data.load_or_generate(rec["points"], root, progress=progress)
    positions, actions = points["observations"][..., :2], points["actions"]
    path = latents_path(rec, root)
    if not path.exists():
        vae, _ = load_vae(vae_dir)
        z = encode_episodes(vae, BallCompositor.for_maze(maze), positions, seed, progress=progress, encoding=encoding)
        tmp = atomic_path(path)
        try:
            with open(tmp, "wb") as f:
                np.savez(f, z=z)
            commit(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)
    try:
        with np.load(path) as f:
            z = f["z"]
    except (OSError, ValueError, KeyError) as e:
        raise ConfigError(f"latent dataset {path} is truncated or corrupt ({e}); delete it to re-encode") from None
    if z.shape[:2] != positions.shape[:2]:
        raise ConfigError(f"latent dataset {path} holds {z.shape[:2]} frames, its point dataset "
                          f"{positions.shape[:2]}; delete it to re-encode")
    return dict(z=z, positions=positions, actions=actions)


def plan_dataset(task, episodes: int | None = None, seed: int = 0, root: Path | None = None,
                 progress: bool = True) -> PlanWindows:
    """The visual task's training windows: latent plans of its horizon and frame stride, start frame
    first (`PlanDataset`), encoded by the VAE in `task.models_root` (default: the committed cpu
    recipe's) as its fitted readouts' encoding says (they must be fitted); the navigate dataset of `episodes` (None: OGBench's 1000) and `seed`."""
    vae_dir, encoding = maze_dir(task.maze, task.models_root) / "vae", task.models.encoding
    data = load_or_encode(task.maze, vae_dir, "train", seed, root, progress, episodes, encoding)
    return PlanWindows(data["z"], task.horizon, task.frame_stride, task=task.name,
                       recipe=latent_recipe(task.maze, vae_dir, "train", seed, episodes, encoding))
