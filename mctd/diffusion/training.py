"""Diffusion-Forcing training (paper Appendix "Diffusion Forcing"; release details in the docstrings).

Per sample: every token draws its own noise level uniformly in [0, T); with prob.
`context_noise_prob` the context token draws from [0, context_max_step) instead; a random cut point
turns all later tokens into pure-noise "padding" weighted `padding_weight`. Loss: x0 MSE weighted by
min(SNR, snr_clip). AdamW with linear warm-up, optional cosine decay and EMA.

Training is resumable: `train_state.pt` (weights, optimiser, EMA, RNG states, step) is written
atomically every `checkpoint_every` steps; rerunning `train` with the same directory continues, and
the next loss equals that of an uninterrupted run.
"""
from __future__ import annotations

import copy
import dataclasses
import json
import math
import resource
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm  # plain text bars: no ipywidgets warning (and its machine path) in notebooks

from mctd import devices
from mctd.config import Preset, TrainConfig
from mctd.errors import ConfigError
from mctd.diffusion import checkpoint
from mctd.diffusion.data import PlanDataset
from mctd.denoiser_config import denoiser_config
from mctd.diffusion.networks import build_network
from mctd.diffusion.sampling import scheduling_matrix
from mctd.diffusion.schedule import NoiseSchedule
from mctd.diffusion.tokens import check_divisible, to_tokens
from mctd.io import atomic_path, commit, trim_log


def pyramid_steps(schedule: NoiseSchedule, batch: int, tokens: int, generator, slope: int = 1) -> torch.Tensor:
    """(batch, tokens) diffusion steps, each sample one uniformly drawn row of the pyramid matrix.

    These are exactly the per-token levels that pyramid denoising (and jumpy simulation, which
    skips rows of the same matrix) feeds the network; -1 marks tokens that are already clean.
    """
    matrix = scheduling_matrix("pyramid", tokens, schedule.sampling_steps, slope)
    rows = torch.randint(0, matrix.shape[0], (batch,), generator=generator)
    return schedule.step_of(matrix[rows])


def diffusion_forcing_loss(net, schedule: NoiseSchedule, x0: torch.Tensor, cfg, generator,
                           stabilization_step: int = 10, pyramid_slope: int = 1) -> torch.Tensor:
    """The weighted x0 loss on a batch of clean token sequences x0 (B, 1 + T, K); token 0 = context.

    per_token (Diffusion Forcing): independent levels, low-noise context, padding past a cut point;
    a `pyramid_fraction` of samples instead takes its plan-token levels from a pyramid row.
    shared (Diffuser): one level for every plan token of a sample; the context stays clean (start
    inpainting) and carries no loss.
    """
    b, n, _ = x0.shape
    T = schedule.timesteps
    if cfg.noise_levels == "shared":
        step = torch.randint(0, T, (b, 1), generator=generator).expand(b, n).clone()
        step[:, 0] = -1
        weight = torch.ones(b, n)
        weight[:, 0] = 0.0
    else:
        step = torch.randint(0, T, (b, n), generator=generator)
        low = torch.rand(b, generator=generator) < cfg.context_noise_prob
        low_step = torch.randint(0, min(cfg.context_max_step, T), (b,), generator=generator)  # short schedules
        step[:, 0] = torch.where(low, low_step, step[:, 0])
        cut = torch.randint(1, n + 1, (b, 1), generator=generator)
        padding = torch.arange(n)[None, :] >= cut
        step = torch.where(padding, torch.full_like(step, T - 1), step)
        weight = torch.where(padding, cfg.padding_weight, 1.0)
        if cfg.pyramid_fraction > 0:
            rows = torch.rand(b, generator=generator) < cfg.pyramid_fraction
            pyramid = pyramid_steps(schedule, b, n - 1, generator, pyramid_slope)
            step[:, 1:] = torch.where(rows[:, None], pyramid, step[:, 1:])
            weight = torch.where(rows[:, None], 1.0, weight)
    if cfg.loss_weighting == "min_snr":
        weight = weight * schedule.snr(step.clamp(min=0)).clamp(max=cfg.snr_clip)
    noise = torch.randn(x0.shape, generator=generator)
    # Levels, weights and noise are drawn on the CPU from the run's generator on every device (a
    # seed names one run); then they join x0 on its device.
    step, weight, noise = step.to(x0.device), weight.to(x0.device), noise.to(x0.device)
    # Clean tokens (step -1) enter exactly clean, labelled like the sampler labels them.
    label = torch.where(step < 0, torch.full_like(step, stabilization_step), step)
    pred = net(schedule.q_sample(x0, step, noise), label)
    return (weight * ((pred - x0) ** 2).mean(-1)).mean()


def _cpu(state):
    """A (nested) state dict with every tensor copied to the CPU: resume states load on any device."""
    if isinstance(state, torch.Tensor):
        return state.cpu()
    if isinstance(state, dict):
        return {k: _cpu(v) for k, v in state.items()}
    if isinstance(state, (list, tuple)):
        return type(state)(_cpu(v) for v in state)
    return state


def learning_rate(cfg, step: int) -> float:
    if step < cfg.warmup_steps:  # warmup_steps <= 0: no warm-up
        return cfg.lr * (step + 1) / cfg.warmup_steps
    if cfg.lr_decay == "cosine":
        done = (step - cfg.warmup_steps) / max(1, cfg.steps - cfg.warmup_steps)
        return cfg.lr * (0.1 + 0.9 * 0.5 * (1 + math.cos(math.pi * min(1.0, done))))
    return cfg.lr


def prepare(preset: Preset, dataset: PlanDataset):
    """The denoiser config (token size from the data, the U-Net's noise levels from training) and
    the checkpoint config dict a run of `preset` on `dataset` writes."""
    stack = preset.data.frame_stack
    if dataset.frame_stride != preset.data.frame_stride:
        raise ConfigError(f"the dataset has frame_stride {dataset.frame_stride}, the preset data.frame_stride "
                          f"{preset.data.frame_stride}; build the dataset with the preset's")
    check_divisible(dataset.frames, stack, f"planned frames (horizon {dataset.horizon} / frame_stride {dataset.frame_stride})")
    derived = dict(token_dim=stack * dataset.state_dim)
    if preset.denoiser.get("architecture") == "unet":  # the U-Net reads one level per sample or per token, as trained
        derived["noise_levels"] = preset.train.noise_levels
    den = denoiser_config(dict(preset.denoiser, **derived))
    config = dict(
        task=dataset.task, preset=preset.name, step=0,
        denoiser=den.to_dict(), schedule=dataclasses.asdict(preset.schedule),
        data=dict(dataclasses.asdict(preset.data), horizon=dataset.horizon, recipe=dataset.recipe),
        normalisation=dict(mean=np.asarray(dataset.mean).tolist(), std=np.asarray(dataset.std).tolist()),
        train=dataclasses.asdict(preset.train),
    )
    return den, config


def initial_state(cfg: TrainConfig, init_dir: Path | None) -> dict | None:
    """The state a new run starts from (None: a fresh initialisation), by `cfg.init_mode`.

    resume: the `train_state.pt` of `init_dir` (the init_from checkpoint), continued exactly:
    weights, optimiser, EMA, RNG states and step. warm_start: its inference weights
    (model.safetensors, the EMA if it kept one) as both raw and EMA weights, a fresh optimiser, RNGs
    seeded by (seed, step), and its step count going on (the learning-rate schedule and `steps` read
    the same step axis; the committed giant U-Net stages were started so). A missing file is a
    ConfigError naming it.
    """
    if not cfg.init_from:
        return None
    if init_dir is None:
        raise ConfigError(f"train.init_from = {cfg.init_from!r} needs the directory of its checkpoint (init_dir)")
    init_dir = Path(init_dir)
    needed = init_dir / ("train_state.pt" if cfg.init_mode == "resume" else "model.safetensors")
    if not needed.exists():
        instead = ("; to start from its weights instead (a fresh optimiser, the step count going on) set train.init_mode=warm_start,"
                   if cfg.init_mode == "resume" else ";")
        raise ConfigError(f"train.init_from = {cfg.init_from!r} (train.init_mode = {cfg.init_mode!r}) needs "
                          f"{needed}, which is missing{instead} or train that checkpoint first "
                          f"(python -m mctd train --preset {cfg.init_from} --out {init_dir} ...)")
    if cfg.init_mode == "resume":
        return torch.load(needed, weights_only=False, map_location="cpu")
    weights, config = checkpoint.read_weights(init_dir), checkpoint.read_config(init_dir)
    return dict(net=weights, ema=weights, opt=None, step=config["step"], elapsed=config.get("train_seconds", 0.0),
                config=config)


def copy_log(source: Path, out_dir: Path) -> None:
    """Start `out_dir`'s training log with `source`'s, so a resumed chain's log covers every step."""
    if (source / "train_log.jsonl").exists():
        tmp = atomic_path(out_dir / "train_log.jsonl")
        tmp.write_text((source / "train_log.jsonl").read_text())
        commit(tmp, out_dir / "train_log.jsonl")


def train(preset: Preset, dataset: PlanDataset, out_dir: Path, progress: bool = True, max_steps: int | None = None,
          time_limit: float | None = None, init_dir: Path | None = None, device=None) -> dict:
    """Train (or resume) the preset's denoiser on `dataset` into `out_dir`; return the config.

    The run ends at `train.last_step(task)`. `max_steps` stops it earlier (a kill at a known point; the
    CLI's --stop-at) and `time_limit`
    after that many seconds of this call (training spread over sessions); both save a checkpoint
    and leave the run resumable. `init_dir`: the `train.init_from` checkpoint's directory (see
    `initial_state`); used only when `out_dir` holds no resume state of its own. `device`: where the
    network, optimiser and batches live (None: this process's, `mctd.devices.current`); checkpoints
    are written from CPU copies, so a run may resume on another device.
    """
    cfg = preset.train
    out_dir = Path(out_dir)
    torch.set_num_threads(cfg.threads)
    den_cfg, config = prepare(preset, dataset)
    schedule = NoiseSchedule(preset.schedule.beta_schedule, preset.schedule.timesteps, preset.schedule.sampling_steps)
    device = devices.resolve(device)
    torch.manual_seed(cfg.seed)
    net = build_network(den_cfg.to_dict()).to(device)
    ema = copy.deepcopy(net).requires_grad_(False) if cfg.ema_decay > 0 else None
    opt = torch.optim.AdamW(net.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    gen = torch.Generator().manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    step, elapsed = 0, 0.0
    state_path = out_dir / "train_state.pt"
    resuming = state_path.exists()
    state = torch.load(state_path, weights_only=False, map_location="cpu") if resuming else initial_state(cfg, init_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if state is not None:
        source = state_path if resuming else f"train.init_from {cfg.init_from!r} ({init_dir})"
        if (denoiser_config(state["config"]["denoiser"]) != denoiser_config(config["denoiser"])
                or state["config"]["data"] != config["data"]):
            raise ValueError(f"{source} was trained with another model or data config; use a new directory")
        net.load_state_dict(state["net"])
        if ema is not None:
            ema.load_state_dict(state["ema"])
        step, elapsed = state["step"], state["elapsed"]
        if not resuming:
            copy_log(Path(init_dir), out_dir)
        if state["opt"] is None:  # a warm start: fresh optimiser, RNGs seeded by where the count goes on
            gen.manual_seed(cfg.seed * 1_000_003 + step)
            rng = np.random.default_rng([cfg.seed, step])
        else:  # a resume: the run goes on exactly
            opt.load_state_dict(state["opt"])
            gen.set_state(state["torch_rng"])
            rng.bit_generator.state = state["numpy_rng"]
    stop = min(cfg.last_step(dataset.task), max_steps or cfg.steps)
    log_path = out_dir / "train_log.jsonl"
    trim_log(log_path, step)  # drop log lines written after the checkpoint we resume from

    def save():
        config.update(step=step, train_seconds=round(elapsed, 1))
        checkpoint.save(out_dir, ema if ema is not None else net, config)
        tmp = atomic_path(state_path)
        torch.save(dict(net=_cpu(net.state_dict()), opt=_cpu(opt.state_dict()), ema=_cpu(ema.state_dict()) if ema else None,
                        torch_rng=gen.get_state(), numpy_rng=rng.bit_generator.state, step=step,
                        elapsed=elapsed, config=config), tmp)
        commit(tmp, state_path)

    began = time.perf_counter()
    bar = tqdm(total=stop, initial=step, desc=f"train {dataset.task}", disable=not progress)
    losses = []
    net.train()
    while step < stop:
        t0 = time.perf_counter()
        batch = torch.from_numpy(dataset.sample(rng, cfg.batch_size)).to(device)
        x0 = to_tokens(batch[:, 1:], preset.data.frame_stack)
        context = batch[:, :1].repeat(1, 1, preset.data.frame_stack)
        for group in opt.param_groups:
            group["lr"] = learning_rate(cfg, step)
        loss = diffusion_forcing_loss(net, schedule, torch.cat([context, x0], dim=1), cfg, gen,
                                      preset.schedule.stabilization_step, preset.schedule.pyramid_slope)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        if ema is not None:
            # EMA warm-up (the usual min(decay, (1 + n) / (10 + n))) keeps early checkpoints from
            # averaging in the random initialisation.
            decay = min(cfg.ema_decay, (1 + step) / (10 + step))
            with torch.no_grad():
                for pe, p in zip(ema.parameters(), net.parameters()):
                    pe.lerp_(p, 1 - decay)
        step += 1
        elapsed += time.perf_counter() - t0
        losses.append(loss.item())
        bar.update(1)
        if step % cfg.log_every == 0 or step == stop:
            line = dict(step=step, loss=float(np.mean(losses)), lr=learning_rate(cfg, step - 1),
                        seconds=round(elapsed, 1),
                        peak_rss_mb=round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1))
            with open(log_path, "a") as f:
                f.write(json.dumps(line) + "\n")
            bar.set_postfix(loss=f"{line['loss']:.4f}")
            losses = []
        out_of_time = time_limit is not None and time.perf_counter() - began > time_limit
        if step % cfg.checkpoint_every == 0 or step == stop or out_of_time:
            save()
        if out_of_time:
            break
    bar.close()
    if not (out_dir / "model.safetensors").exists():
        save()
    return config
