"""Lever 2 for large's planner (issue 37): does a stronger KL term give a smoother latent path?

Large's U-Net plans step twice as far as its data and all warp (plan_steps_cpu_unet_*.txt); one planned
frame moves 0.43-0.52 of a latent dimension's std on large against 0.29-0.48 on medium
(latent_roughness.txt). This trains the library's VAE with `beta` (the KL weight; the canonical VAE has
1.0) on MAZE's navigate frames, then measures, beside the committed VAE on the same frames: the
reconstruction (`mctd.visual.quality.reconstruction_report`, 1,050 validation positions), the KL in nats,
and one stride-5 step's std as a share of each latent dimension's std (latent means, the first
EPISODES training episodes). Smoother means a smaller share; only then is a U-Net worth training on it.

    python experiments/visual_maze/kl_roughness.py MAZE BETA STEPS [EPISODES]   # runs/kl_roughness/MAZE_bBETA
"""
import json
import sys
from pathlib import Path

import numpy as np
import torch

from latent_roughness import step_share  # this folder's script (on sys.path when run as a script)
from mctd.tasks import get_task, pointmaze_data
from mctd.tasks.visual_data import encode_episodes
from mctd.tasks.visual_frames import BallCompositor
from mctd.visual.models import maze_dir
from mctd.visual.quality import reconstruction_report
from mctd.visual.training import VAETrainConfig, load_vae, train_vae
from mctd.visual.vae import VAEConfig


def roughness(vae, renderer, positions: np.ndarray) -> dict:
    with torch.no_grad():
        z = encode_episodes(vae, renderer, positions, 0, encoding="mean")
    std, share = step_share(z)
    return dict(latent_std=[round(float(v), 3) for v in std], step_share=[round(float(v), 3) for v in share],
                step_share_median=round(float(np.median(share)), 3))


def main() -> None:
    maze, beta, steps = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    episodes = int(sys.argv[4]) if len(sys.argv) > 4 else 100
    torch.set_num_threads(1)
    positions = pointmaze_data.load_or_generate(pointmaze_data.recipe(maze))["observations"][..., :2]
    renderer = BallCompositor.for_maze(maze)
    out = Path("runs/kl_roughness") / f"{maze}_b{beta:g}"
    train_vae(positions, renderer, out, VAEConfig(beta=beta), VAETrainConfig(steps=steps), progress=False)
    probe = pointmaze_data.load_or_generate(pointmaze_data.recipe(maze, split="val"))["observations"][:50, ::50, :2]
    canonical = maze_dir(maze, get_task(f"visual-pointmaze-{maze}").models_root) / "vae"
    for name, path in (("canonical (beta 1)", canonical), (f"beta {beta:g}", out)):
        vae, config = load_vae(path)
        last = json.loads((Path(path) / "train_log.jsonl").read_text().splitlines()[-1])
        print(json.dumps(dict(vae=name, step=config["step"], kl_nats=round(last["kl"], 2),
                              reconstruction=round(last["reconstruction"], 2),
                              **reconstruction_report(vae, renderer, probe.reshape(-1, 2)),
                              **roughness(vae, renderer, positions[:episodes]))), flush=True)


if __name__ == "__main__":
    main()
