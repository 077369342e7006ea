"""Does the VAE put the ball in its reconstructions? Short runs of VAE variants on medium's navigate
frames, each measured by `mctd.visual.quality.reconstruction_report` on 1,050 dataset positions.

    python experiments/visual_maze/vae_variants.py VARIANT STEPS   # one variant; runs/vae_variants/VARIANT
Variants (README.md here has what each measured): plain (the first VAE: the encoder sees the frame,
no coordinates, decoder not on the empty maze), coords_base (CoordConv encoder, decoder on the empty
maze), ae_conv_lr1e3 (coords_base without the KL term, lr 1e-3); *_warmup: the KL weight rises from 0
over the first 1,000 steps (the others: none); sub_conv_warmup: the encoder sees frame - empty maze,
coords_base otherwise, warm-up (the defaults). Prints one JSON line: variant, step, report.
"""
import json
import sys
from pathlib import Path

import numpy as np

from mctd.tasks import pointmaze_data
from mctd.tasks.visual_frames import BallCompositor
from mctd.visual.quality import reconstruction_report
from mctd.visual.training import VAETrainConfig, load_vae, train_vae
from mctd.visual.vae import VAEConfig

FRAME = dict(background_input=False)
VARIANTS = {"plain": dict(FRAME, coordinates=False, background_base=False), "coords_base": FRAME,
            "plain_warmup": dict(FRAME, coordinates=False, background_base=False), "coords_base_warmup": FRAME,
            "ae_conv_lr1e3": dict(FRAME, beta=0.0), "sub_conv_warmup": {}}

variant, steps = sys.argv[1], int(sys.argv[2])
positions = pointmaze_data.load_or_generate(pointmaze_data.recipe("medium"))["observations"][..., :2]
renderer = BallCompositor.for_maze("medium")
out = Path("runs/vae_variants") / variant
warmup = 1000 if variant.endswith("_warmup") else 0
lr = 1e-3 if "lr1e3" in variant else 3e-4
train_vae(positions, renderer, out, VAEConfig(**VARIANTS[variant]),
          VAETrainConfig(steps=steps, kl_warmup_steps=warmup, lr=lr),
          progress=False)
vae, config = load_vae(out)
probe = pointmaze_data.load_or_generate(pointmaze_data.recipe("medium", split="val"))["observations"][:50, ::50, :2]
print(json.dumps(dict(variant=variant, step=config["step"], train_seconds=config["train_seconds"],
                      **reconstruction_report(vae, renderer, probe.reshape(-1, 2)))), flush=True)
