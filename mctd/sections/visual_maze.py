"""Section 5.4, the visual point maze: Table 3's columns, our rows beside the paper's.

Planners and their settings are the point maze's (`sections.maze`): the same Table 1 MCTD (the
tree planners' default), the same sparse models, here trained on latents. The appendix's guidance
set for both MCTD columns, {0, 0.1, 0.5, 1, 2}, is the tree planners' default set (tested).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from mctd.checkpoints import get_visual_models, has_checkpoint
from mctd.config import load_preset
from mctd.diffusion import checkpoint
from mctd.errors import ConfigError, choice
from mctd.eval.replay import replay_report
from mctd.eval.store import EpisodeStore
from mctd.eval.episodes import run_episode
from mctd.eval.plots import save_figure
from mctd.eval.cells import load_model_and_task
from mctd.eval.sweep import run_sweep
from mctd.planners.registry import build_planner, model_preset
from mctd.eval.tables import write_table
from mctd.sections.maze import FAST_MCTD, RELEASE_MCTD
from mctd.sections.maze_failures import failure_section
from mctd.sections.paper_table import run_table
from mctd.tasks import pointmaze_data, visual_data
from mctd.tasks.visual_frames import BallCompositor, MujocoFrames, fidelity, probe_positions
from mctd.tasks.visual_pointmaze import VisualPointMaze
from mctd.visual.models import VisualModels, position_error, read_recipe
from mctd.visual.plan_steps import plan_step_report
from mctd.visual.quality import ball_positions, reconstruction_report

VISUAL_GUIDANCE = (0.0, 0.1, 0.5, 1.0, 2.0)  # appendix "Guidance Scales", MCTD and MCTD-Replanning
TABLE3_COLUMNS = [
    ("Diffuser", "diffuser", {}), ("Diffuser-Replanning", "diffuser_replanning", {}),
    ("Diffusion Forcing", "diffusion_forcing", {}),
    ("MCTD", "mctd", RELEASE_MCTD), ("MCTD-Replanning", "mctd_replanning", RELEASE_MCTD),
    ("Fast-MCTD (tuned)", "parallel_mctd", FAST_MCTD)]


# One seed of the MCTD column on frames MuJoCo renders instead of the compositor (issue 37: both ways,
# outcomes compared per episode); the composited column's episodes are Table 3's.
RENDERER_COLUMNS = [("MCTD, composited frames", "mctd", RELEASE_MCTD),
                    ("MCTD, MuJoCo frames", "mctd", dict(RELEASE_MCTD, renderer="mujoco"))]


def renderer_check(preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
                   overrides: dict | None = None, checkpoints_root: Path | None = None, train_if_missing: bool = False,
                   progress: bool = True, run_missing: bool = True) -> list[dict]:
    """Run (resuming) MCTD on both renderers' frames (`RENDERER_COLUMNS`) into `out_dir`; return the
    per-episode outcomes side by side (task, task id, seed, success and steps on each)."""
    columns = [(label, m, dict(o, **(overrides or {}).get(m, {}))) for label, m, o in RENDERER_COLUMNS]
    run_table("renderer_check", columns, preset, [f"visual-pointmaze-{m}" for m in mazes], task_ids, seeds, out_dir,
              checkpoints_root, train_if_missing, progress, run_missing, dict(mazes=mazes))
    episodes = {}
    for r in run_sweep(EpisodeStore(Path(out_dir) / "episodes.jsonl"), preset, [f"visual-pointmaze-{m}" for m in mazes],
                       [], task_ids, seeds, checkpoints_root=checkpoints_root, progress=False, variants=columns,
                       run_missing=False):  # the episodes just tabulated, each with its column's label
        renderer = "mujoco" if r["label"] == RENDERER_COLUMNS[1][0] else "composite"
        episodes.setdefault((r["task"], r["task_id"], r["seed"]), {})[renderer] = r
    return [dict(task=t, task_id=i, seed=s, **{f"{k}_{field}": e[k][field] for k in ("composite", "mujoco")
                                               for field in ("success", "steps") if k in e})
            for (t, i, s), e in sorted(episodes.items())]


def table3_columns(methods: list[str] | None = None, overrides: dict | None = None) -> list[tuple]:
    """Table 3's columns (`methods`: those only; an unknown one is a ConfigError naming the choices),
    `overrides` {method: {parameter: value}} on top of every column of that method."""
    known = [m for _, m, _ in TABLE3_COLUMNS]
    for m in methods or ():
        if m not in known:
            raise choice("Table 3 method", m, known)
    return [(label, m, dict(o, **(overrides or {}).get(m, {}))) for label, m, o in TABLE3_COLUMNS
            if methods is None or m in methods]


def table3(preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
           methods: list[str] | None = None, overrides: dict | None = None, checkpoints_root: Path | None = None,
           train_if_missing: bool = False, progress: bool = True, run_missing: bool = True) -> list[dict]:
    """Run (resuming) Table 3 on the visual mazes `mazes` ("medium", "large") into `out_dir`;
    `overrides` {method: {parameter: value}} go on top of every column of that method."""
    return run_table("table3_visual", table3_columns(methods, overrides), preset, [f"visual-pointmaze-{m}" for m in mazes],
                     task_ids, seeds,
                     out_dir, checkpoints_root, train_if_missing, progress, run_missing, dict(mazes=mazes),
                     split_failures=True)  # the inverse dynamics is a learned performer too


def table3_failure_classes(preset: str, mazes: list[str], task_ids: list[int], seeds: list[int], out_dir: Path,
                           methods: list[str] | None = None, overrides: dict | None = None,
                           checkpoints_root: Path | None = None, run_missing: bool = True) -> list[dict]:
    """Section 01's failure classes (no goal-reaching plan, through a wall, too fast, the performer)
    for Table 3's failed episodes in `out_dir`'s store (`methods`: those columns only), each re-run once
    with its trajectory (`sections.maze_failures`, kept in failures.jsonl), into
    `table3_visual_failure_classes`; `run_missing=False` tabulates the kept classifications only."""
    return failure_section(preset, mazes, task_ids, seeds, out_dir, checkpoints_root=checkpoints_root,
                           columns=table3_columns(methods, overrides),
                           run_missing=run_missing,
                           table="table3_visual_failure_classes", task_prefix="visual-pointmaze-")


def frames_check(maze: str, probes: int) -> dict:
    """The composited frames against MuJoCo's at `probes` positions (a third anywhere, a third
    against a wall, a third in corners): `visual_frames.fidelity`, and frames per second of each."""
    compositor, reference = BallCompositor.for_maze(maze), MujocoFrames(maze)
    try:
        report = fidelity(compositor, reference, probe_positions(reference.env.unwrapped.maze_map, probes))
    finally:
        reference.close()
    return dict(task=f"visual-pointmaze-{maze}", probes=probes, **{k: round(v, 4) for k, v in report.items()})


def frames_figure(maze: str, out: Path, positions=((3.0, 4.0), (12.2, 8.4))) -> Path:
    """The same positions by MuJoCo and by the compositor, side by side, and their difference."""
    import matplotlib.pyplot as plt

    compositor, reference = BallCompositor.for_maze(maze), MujocoFrames(maze)
    try:
        frames = [(reference.render(xy), compositor.render(xy)) for xy in positions]
    finally:
        reference.close()
    fig, axes = plt.subplots(len(frames), 3, figsize=(7.5, 2.6 * len(frames)), squeeze=False)
    for row, (mujoco, composite) in zip(axes, frames):
        diff = np.abs(mujoco.astype(int) - composite.astype(int)).max(-1)
        for ax, image, title in zip(row, (mujoco, composite, diff), ("MuJoCo", "composited", "|difference| (of 255)")):
            ax.imshow(image, vmin=0, vmax=255 if image.ndim == 2 else None, cmap="magma" if image.ndim == 2 else None)
            ax.set_title(title, fontsize=9)
            ax.axis("off")
    path = Path(out) / f"frames_{maze}.png"
    save_figure(fig, path)
    return path


def validation_probe(maze: str, episodes: int | None, root: Path | None = None, every: int = 50, at_most: int = 50):
    """Positions of the navigate validation split, every `every` steps of its first `at_most` episodes."""
    rec = pointmaze_data.recipe(maze, episodes=episodes, split="val")
    return pointmaze_data.load_or_generate(rec, root, progress=False)["observations"][:at_most, ::every, :2].reshape(-1, 2)


def validation_latents(recipe: str, maze: str, models: VisualModels, dataset_root: Path | None = None) -> dict:
    """The navigate dataset's held-out split of `maze` through `models`' VAE, as perception recipe
    `recipe` sizes and seeds it ({"z", "positions", "actions"}; encoded and cached on first use)."""
    _, _, readout_cfg, episodes = read_recipe(recipe)
    return visual_data.load_or_encode(maze, models.directory / "vae", "val", readout_cfg.seed, dataset_root, False,
                                      episodes, models.encoding)


def models_section(preset: str, maze: str, out: Path, checkpoints_root: Path | None = None,
                   train_if_missing: bool = False, segments: int = 100, dataset_root: Path | None = None) -> list[dict]:
    """Every perception model of `maze` measured alone, before any planning: the VAE's
    reconstructions (the ball shown, where), the estimator's held-out error, the inverse dynamics'
    held-out action error and its replay of held-out trajectories as plans (`eval.replay`); tidy
    rows, also written to `<out>/visual_models_<maze>.csv`, and a reconstruction grid."""
    recipe = load_preset(preset).visual.recipe
    folder = get_visual_models(recipe, maze, checkpoints_root, train_if_missing, dataset_root)
    models = VisualModels.load(maze, folder)
    episodes = read_recipe(recipe)[3]
    renderer = BallCompositor.for_maze(maze)
    recon = reconstruction_report(models.vae, renderer, validation_probe(maze, episodes, dataset_root))
    val = validation_latents(recipe, maze, models, dataset_root)
    est = position_error(models.estimator, val["z"], val["positions"])
    dyn = checkpoint.read_config(models.directory / "inverse_dynamics", keys=())["held_out"]
    task = VisualPointMaze(maze, frame_stride=models.stride, models_root=folder)
    replay = replay_report(task, val, segments=segments)
    task_name = f"visual-pointmaze-{maze}"
    frames, latents, pairs = f"{recon['frames']} validation frames", f"{val['z'][..., 0].size} validation latents", \
        f"{val['z'][:, models.stride:, 0].size} validation triples"
    replays = f"{replay['segments']} validation segments of {replay['horizon']} steps"
    values = [("VAE", "ball shown in reconstructions (%)", 100 * recon["ball_shown"], frames),
              ("VAE", "reconstructed ball's distance, median (units)", recon["ball_error_median"], frames),
              ("VAE", "reconstructed ball's distance, 95th percentile (units)", recon["ball_error_p95"], frames),
              ("VAE", "pixel error, mean (of 255)", recon["pixel_mae"], frames),
              ("position estimator", "error, mean (units)", est["mean"], latents),
              ("position estimator", "error, 95th percentile (units)", est["p95"], latents),
              ("inverse dynamics", "action error, mean", dyn["mean"], pairs),
              ("inverse dynamics", "action size, mean (for scale)", dyn["target_norm"], pairs),
              ("inverse dynamics", "replayed plans reaching their end (%)", 100 * replay["reached"], replays),
              ("inverse dynamics", "replay's final distance, median (units)", replay["final_distance_median"], replays)]
    # one measurement each (n = 1); what it was measured on is in the setting column
    rows = [dict(task=task_name, method=model, setting=f"{recipe} perception models; {on}", metric=metric,
                 mean=round(float(v), 4), std=0.0, n=1, source="ours") for model, metric, v, on in values]
    write_table(rows, out, f"visual_models_{maze}")
    reconstruction_grid(models.vae, renderer, validation_probe(maze, episodes, dataset_root)[:8],
                        Path(out) / f"reconstructions_{maze}.png")
    return rows


PLANNING_MODELS = (("Diffusion Forcing", "diffusion_forcing"), ("Diffuser", "diffuser"))  # MCTD plans with DF's
STEP_METRICS = (("step_median", "step between planned frames, median (units)"),
                ("step_p95", "step between planned frames, 95th percentile (units)"),
                ("step_largest", "step between planned frames, largest (units)"),
                ("first_step_median", "first step from the start, median (units)"),
                ("warping", "with a step over the warp threshold (%)"))


def planners_section(preset: str, maze: str, out: Path, checkpoints_root: Path | None = None,
                     train_if_missing: bool = False, episodes: int = 20, dataset_root: Path | None = None) -> list[dict]:
    """The planning models of `maze` measured before any planning (`mctd.visual.plan_steps`): from
    the starts of `episodes` held-out episodes, one unguided one-pass plan each against those episodes'
    own steps, in estimated positions; each model `preset` has a checkpoint for (`PLANNING_MODELS`).
    Tidy rows, also written to `<out>/visual_planners_<maze>.csv`."""
    task_name, recipe, rows, z = f"visual-pointmaze-{maze}", load_preset(preset).visual.recipe, [], None
    for label, method in PLANNING_MODELS:
        mp = model_preset(method, preset, task_name)
        if not train_if_missing and not has_checkpoint(mp, task_name, checkpoints_root):
            continue
        model, task = load_model_and_task(mp, task_name, checkpoints_root, train_if_missing)
        if z is None:  # both models see through the same perception models: one read of the held-out split
            z = validation_latents(recipe, maze, task.models, dataset_root)["z"][:episodes]
        report = plan_step_report(model, task, z)
        if not rows:
            rows += step_rows(task_name, "held-out data", f"{len(z)} episodes at stride {model.frame_stride}",
                              report["data"], len(z))
        rows += step_rows(task_name, label, f"{mp} step {model.config['step']}: one unguided one-pass plan from each "
                          f"of {len(z)} held-out starts", report["plans"], len(z))
    write_table(rows, out, f"visual_planners_{maze}")
    return rows


def step_rows(task_name: str, method: str, setting: str, summary: dict, n: int) -> list[dict]:
    """Tidy rows of one `plan_steps.step_summary` (the warping share in %)."""
    return [dict(task=task_name, method=method, setting=setting, metric=metric,
                 mean=round(summary[key] * (100 if key == "warping" else 1), 4), std=0.0, n=n, source="ours")
            for key, metric in STEP_METRICS]


def reconstruction_grid(vae, renderer, positions, path: Path) -> Path:
    """Frames (top row) and the VAE's reconstructions from z's mean (bottom row), a white ring around
    the ball's true position and a cyan mark just above where the reconstruction's ball was found."""
    import matplotlib.pyplot as plt

    frames = renderer.render_batch(positions)
    with torch.no_grad():
        recon = vae.decode_frames(vae.encode(torch.from_numpy(frames))[0]).numpy()
    found, _ = ball_positions(recon, renderer.arrays["background"], renderer.projection)
    fig, axes = plt.subplots(2, len(frames), figsize=(1.6 * len(frames), 3.4), squeeze=False)
    for k in range(len(frames)):
        for row, image in enumerate((frames[k], recon[k])):
            axes[row, k].imshow(image)
            axes[row, k].axis("off")
        true_px, found_px = renderer.projection.pixel(positions[k]) - 0.5, renderer.projection.pixel(found[k]) - 0.5
        axes[1, k].plot(*true_px, "o", mfc="none", mec="white", mew=0.8, ms=16)  # around the ball, not on it
        if np.isfinite(found_px).all():
            axes[1, k].plot(found_px[0], found_px[1] - 5, "v", color="cyan", ms=4)  # just above where it was found
    axes[0, 0].set_title("frames", fontsize=9, loc="left")
    axes[1, 0].set_title("reconstructions", fontsize=9, loc="left")
    save_figure(fig, path)
    return Path(path)


def perception_missing(preset: str, maze: str, checkpoints_root: Path | None = None) -> str | None:
    """None if `preset`'s perception models of `maze` are all there, else what is missing and the
    commands that make it (nothing is trained)."""
    try:
        get_visual_models(load_preset(preset).visual.recipe, maze, checkpoints_root)
    except ConfigError as e:
        return str(e)
    return None


FIGURE_COLUMNS = ("Diffusion Forcing", "MCTD")  # the Table 3 columns the plan figure shows


def plan_figure(preset: str, maze: str, out_dir: Path, task_id: int = 1, seed: int = 0, overrides: dict | None = None,
                checkpoints_root: Path | None = None, train_if_missing: bool = False, frames_shown: int = 8) -> Path:
    """The paper's visual-maze figures from one seeded episode per FIGURE_COLUMNS column: each
    column's first plan decoded to frames (a strip of `frames_shown`), and its positions as the
    evaluator reads them (estimated, running median: `plan_positions`) drawn on the empty maze with the
    start and goal. Diffusion Forcing's first plan is its one-pass plan (its collapse without
    replanning, appendix); MCTD's is its search's."""
    import matplotlib.pyplot as plt

    task_name = f"visual-pointmaze-{maze}"
    columns = [c for c in TABLE3_COLUMNS if c[0] in FIGURE_COLUMNS]
    fig, axes = plt.subplots(len(columns), frames_shown + 1, figsize=(1.5 * (frames_shown + 1) + 1.5, 2.0 * len(columns)),
                             squeeze=False, gridspec_kw=dict(width_ratios=[2.2] + [1] * frames_shown))
    renderer = BallCompositor.for_maze(maze)
    for row, (label, method, params_override) in zip(axes, columns):
        model, task = load_model_and_task(model_preset(method, preset, task_name), task_name, checkpoints_root,
                                          train_if_missing)
        planner, horizon, _ = build_planner(method, model, task, dict(params_override, **(overrides or {}).get(method, {})))
        episode = run_episode(task, planner, task_id, seed, horizon, keep_trajectory=True)
        first = episode["plans"][0]
        plan_xy, start_xy = task.plan_positions(first["plan"], first["start"])   # what the evaluator reads
        pixels = renderer.projection.pixel(np.concatenate([start_xy[None], plan_xy])) - 0.5
        start_goal = renderer.projection.pixel(task.estimate(np.stack([first["start"], episode["goal"]]))) - 0.5
        row[0].imshow(renderer.arrays["background"])
        row[0].plot(*pixels.T, ".", color="gold", ms=3)
        row[0].plot(*start_goal[0], "o", color="white", mec="black", ms=7)
        row[0].plot(*start_goal[1], "*", color="red", mec="black", ms=11)
        row[0].set_title(f"{label}: {'success' if episode['success'] else 'failure'}", fontsize=9)
        with torch.no_grad():
            picks = np.unique(np.linspace(0, len(first["plan"]) - 1, frames_shown).round().astype(int))
            decoded = task.models.vae.decode_frames(torch.as_tensor(first["plan"][picks], dtype=torch.float32)).numpy()
        for ax, image, k in zip(row[1:], decoded, picks):
            ax.imshow(image)
            ax.set_title(f"frame {k}", fontsize=7)
        for ax in row:
            ax.axis("off")
    path = Path(out_dir) / f"plans_{maze}.png"
    save_figure(fig, path)
    return path
