"""Train (or resume) the visual point maze's VAE on frames of the navigate dataset's positions.

Frames are rendered on the fly from dataset positions (`mctd.tasks.visual_frames`: ~10k frames per
CPU-second), so no frame is stored. A checkpoint directory holds `model.safetensors` (the VAE),
`config.json` (`kind`, VAE config, training settings, data recipe, step) and, while training,
`train_state.pt` (weights, optimiser, RNG states, step) so a killed run resumes exactly.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from mctd.diffusion import checkpoint
from mctd.errors import ConfigError
from mctd.io import StepCadence, atomic_path, commit, trim_log
from mctd.visual.vae import FrameVAE, VAEConfig

KIND = "visual VAE"


@dataclass
class VAETrainConfig:
    steps: int = 20_000
    batch_size: int = 64
    lr: float = 3e-4
    kl_warmup_steps: int = 1000   # the KL weight rises linearly from 0 to beta over these steps (as in the
                                  # variant that first kept the ball: experiments/visual_maze/vae_variants/)
    checkpoint_every: int = 1000
    log_every: int = 200
    seed: int = 0
    threads: int = 1


def train_vae(positions: np.ndarray, renderer, out_dir: Path, vae: VAEConfig | None = None,
              train: VAETrainConfig | None = None, data: dict | None = None, max_steps: int | None = None,
              time_limit: float | None = None, progress: bool = True) -> dict:
    """Train (or resume) a FrameVAE on frames `renderer.render_batch(positions[batch])` into
    `out_dir`; `data` (the positions' recipe) is recorded and must match on resume."""
    vae, cfg = vae or VAEConfig(), train or VAETrainConfig()
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    model = FrameVAE(vae)
    model.set_background(torch.from_numpy(np.asarray(renderer.arrays["background"])))
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    gen, rng = torch.Generator().manual_seed(cfg.seed), np.random.default_rng(cfg.seed)
    background = torch.from_numpy(np.asarray(renderer.arrays["background"]))
    config = dict(kind=KIND, vae=vae.to_dict(), train=asdict(cfg), data=data or {}, step=0)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    state_path, step, elapsed = out_dir / "train_state.pt", 0, 0.0
    parts = dict(model=model, opt=opt)
    if state_path.exists():
        step, elapsed = checkpoint.load_resume_state(state_path, parts, gen, rng, ("vae", "data"), config, "VAE or data")
    stop = min(cfg.steps, max_steps) if max_steps is not None else cfg.steps
    trim_log(out_dir / "train_log.jsonl", step)

    def save():
        config.update(step=step, train_seconds=round(elapsed, 1))
        checkpoint.save(out_dir, model, config)
        checkpoint.save_resume_state(state_path, parts, gen, rng, step, elapsed, config)

    cadence = StepCadence(out_dir, cfg.log_every, cfg.checkpoint_every, stop, save, time_limit, progress)
    while step < stop:
        t0 = time.perf_counter()
        frames = torch.from_numpy(renderer.render_batch(positions[rng.integers(0, len(positions), cfg.batch_size)]))
        beta = vae.beta * min(1.0, step / cfg.kl_warmup_steps) if cfg.kl_warmup_steps else vae.beta
        loss, recon, kl = model.loss(frames, background, gen, beta)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        step += 1
        elapsed += time.perf_counter() - t0
        if cadence.done(step, elapsed, reconstruction=recon.item(), kl=kl.item()):
            break
    if not (out_dir / "model.safetensors").exists():
        save()
    return config


def export_vae(source: Path, dest: Path) -> Path:
    """What downstream models need of a trained VAE, to commit: its weights as float16, config and
    log (never `train_state.pt`), written atomically into `dest`."""
    source, dest = Path(source), Path(dest)
    load_vae(source)  # a ConfigError unless `source` holds a trained VAE
    dest.mkdir(parents=True, exist_ok=True)
    for name in ("model.safetensors", "train_log.jsonl", "config.json"):  # the config (its step) last
        if (source / name).exists():
            tmp = atomic_path(dest / name)
            try:
                tmp.write_bytes((source / name).read_bytes())
                commit(tmp, dest / name)
            finally:
                tmp.unlink(missing_ok=True)
    checkpoint.convert_weights(dest, "float16")
    return dest


def load_vae(directory: Path) -> tuple[FrameVAE, dict]:
    """A trained VAE (eval mode, float32) and its config; a ConfigError for anything else."""
    config = checkpoint.read_config(directory, keys=())
    if config.get("kind") != KIND:
        raise ConfigError(f"{directory} is not a {KIND} checkpoint (kind {config.get('kind')!r})")
    vae = FrameVAE(VAEConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in config["vae"].items()}))
    vae.load_state_dict({k: v.float() for k, v in checkpoint.read_weights(directory).items()})
    return vae.eval().requires_grad_(False), config
