"""An early look at the readouts (issue 37), before the VAE finished: the medium VAE at step 8,000 of
20,000 (runs/models/vae_medium exported with `mctd.visual.training.export_vae` into
/tmp/vprobe/models/pointmaze-medium/vae), latents of 200 train and 60 validation episodes, the
estimator and the inverse dynamics fitted 6,000 steps, 20 validation segments replayed.
Output: readouts_probe.txt (encoding 319 s beside two other jobs).

    python experiments/visual_maze/readouts_probe.py
"""
import json, time
from pathlib import Path
import numpy as np
from mctd.visual.models import ReadoutConfig, fit_readouts, maze_dir
from mctd.visual.training import load_vae
from mctd.tasks import visual_data, pointmaze_data
from mctd.tasks.visual_frames import BallCompositor
from mctd.tasks.visual_pointmaze import VisualPointMaze
from mctd.eval.replay import replay_report
root = Path("/tmp/vprobe/models")
d = maze_dir("medium", root)
vae, _ = load_vae(d / "vae")
r = BallCompositor.for_maze("medium")
def part(split, n):
    pts = pointmaze_data.load_or_generate(pointmaze_data.recipe("medium", split=split), progress=False)
    pos, act = pts["observations"][:n, :, :2], pts["actions"][:n]
    return dict(z=visual_data.encode_episodes(vae, r, pos, 0), positions=pos, actions=act)
t = time.time()
train, val = part("train", 200), part("val", 60)
print("encode s", round(time.time() - t), flush=True)
rep = fit_readouts(train, val, d, "probe", "medium", ReadoutConfig(steps=6000, samples=100_000))
print(json.dumps(rep), flush=True)
task = VisualPointMaze("medium", models_root=root)
t = time.time()
print(replay_report(task, val, segments=20), round(time.time() - t), flush=True)
