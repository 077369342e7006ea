"""How far one planned frame (5 env steps) moves in the latent plans' space against positions' (issue 37).

Reads the cached latent-mean dataset the planner trains on and the point dataset it was rendered from;
prints per dimension the std of one stride-5 step as a share of the dimension's std (what a denoiser
must keep between neighbouring frames in normalised units).

    python experiments/visual_maze/latent_roughness.py [MAZE]
"""
import sys

import numpy as np

STRIDE = 5  # the cpu recipe's planned-frame spacing (env steps)


def step_share(x: np.ndarray, stride: int = STRIDE) -> tuple[np.ndarray, np.ndarray]:
    """Per dimension of episodes `x` (E, T, D): its std, and one `stride` step's std as a share of it."""
    flat, step = x.reshape(-1, x.shape[-1]), np.diff(x[:, ::stride], axis=1).reshape(-1, x.shape[-1])
    return flat.std(0), step.std(0) / flat.std(0)


def main() -> None:
    from mctd.tasks import get_task, visual_data
    from mctd.visual.models import maze_dir

    maze = sys.argv[1] if len(sys.argv) > 1 else "medium"
    task = get_task(f"visual-pointmaze-{maze}")
    data = visual_data.load_or_encode(maze, maze_dir(maze, task.models_root) / "vae", "train", 0, None, False, None,
                                      task.models.encoding)
    for name, x in (("latent", data["z"]), ("position", data["positions"])):
        std, share = step_share(x)
        print(f"{maze} {name:8s} std {np.round(std, 3)}; one frame's step std / std {np.round(share, 3)}")


if __name__ == "__main__":
    main()
