"""How far one planned frame (5 env steps) moves in the latent plans' space against positions' (issue 37).

Reads the cached latent-mean dataset the planner trains on and the point dataset it was rendered from;
prints per dimension the std of one stride-5 step as a share of the dimension's std (what a denoiser
must keep between neighbouring frames in normalised units).

    python experiments/visual_maze/latent_roughness.py [MAZE]
"""
import sys

import numpy as np

from mctd.tasks import get_task, pointmaze_data, visual_data
from mctd.visual.models import maze_dir

MAZE = sys.argv[1] if len(sys.argv) > 1 else "medium"
task = get_task(f"visual-pointmaze-{MAZE}")
data = visual_data.load_or_encode(MAZE, maze_dir(MAZE, task.models_root) / "vae", "train", 0, None, False, None,
                                  task.models.encoding)
for name, x in (("latent", data["z"]), ("position", data["positions"])):
    flat = x.reshape(-1, x.shape[-1])
    step = np.diff(x[:, ::5], axis=1).reshape(-1, x.shape[-1])
    print(f"{MAZE} {name:8s} std {np.round(flat.std(0), 3)}; one frame's step std / std {np.round(step.std(0) / flat.std(0), 3)}")
