"""Command line: `python -m mctd {generate,sprites,vae,train,performer,expert,quality,gate,sweep,failures,convert} ...` (see `python -m mctd -h`)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mctd.config import key_values, load_preset
from mctd.errors import ConfigError, choice


def _overrides(pairs):
    return key_values(pairs, "--set expects section.key=value")


def _method_overrides(pairs) -> dict:
    """["mctd.max_search=10", ...] -> {"mctd": {"max_search": 10}} (values read as YAML)."""
    import yaml

    out = {}
    for key, value in _overrides(pairs).items():
        method, _, param = key.partition(".")
        if not param:
            raise ConfigError(f"--set expects method.key=value, got {key!r}")
        out.setdefault(method, {})[param] = yaml.safe_load(value)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mctd", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    on_device = argparse.ArgumentParser(add_help=False)  # the commands that train or plan with a denoiser
    on_device.add_argument("--device", default="cpu",
                           help="torch device of the denoiser, its guidance and the tree's batches: cpu (default), "
                                "cuda, cuda:N, mps (mctd.devices)")
    g = sub.add_parser("generate", help="generate offline OGBench datasets (resumable)")
    g.add_argument("mazes", nargs="+", metavar="NAME",
                   help="point mazes (medium, large, giant), ant mazes (antmaze-medium ... antmaze-giant: give "
                        "--expert) or cube tasks (cube-single ... cube-quadruple)")
    g.add_argument("--dataset", default="navigate", help="point maze: navigate or stitch")
    g.add_argument("--size", default="paper", help="cubes: paper (OGBench's episode counts) or cpu (ours, smaller)")
    g.add_argument("--expert", default=None, metavar="DIR", help="ant mazes: the trained expert (python -m mctd expert)")
    g.add_argument("--episodes", type=int, default=None, help="ant mazes: episodes (default: OGBench's)")
    g.add_argument("--splits", nargs="+", default=["train", "val"])
    g.add_argument("--root", default=None, help="dataset cache root (default: $MCTD_CACHE or ~/.cache/mctd)")
    sp = sub.add_parser("sprites", help="render the visual point maze's ball sprites (mctd.tasks.visual_frames)")
    sp.add_argument("mazes", nargs="+", metavar="MAZE", help="medium, large")
    sp.add_argument("--out", default=None, help="folder of pointmaze-<maze>.npz (default: the committed checkpoints/sprites/)")
    sp.add_argument("--probes", type=int, default=300, help="positions its frames are compared with MuJoCo's at")
    sp.add_argument("--check", action="store_true", help="only compare the existing sprites with MuJoCo (no rendering)")
    va = sub.add_parser("vae", help="train (or resume) the visual maze's frame VAE (mctd.visual) on a navigate dataset")
    va.add_argument("--maze", required=True, help="medium or large")
    va.add_argument("--out", required=True)
    va.add_argument("--recipe", default="cpu", help="params/visual/<recipe>.yaml (default cpu)")
    va.add_argument("--steps", type=int, default=None, help="optimiser steps (default: the recipe's)")
    va.add_argument("--minutes", type=float, default=None, help="stop (resumably) after this many minutes")
    va.add_argument("--root", default=None, help="dataset cache root (default: $MCTD_CACHE or ~/.cache/mctd)")
    va.add_argument("--export", default=None, metavar="DEST",
                    help="once trained, write its float16 weights, config and log into DEST (e.g. checkpoints/visual_cpu/pointmaze-medium/vae)")
    ro = sub.add_parser("readouts", help="encode the navigate data with a maze's VAE and fit its position estimator "
                                         "and inverse dynamics (mctd.visual.models)")
    ro.add_argument("--maze", required=True, help="medium or large")
    ro.add_argument("--recipe", default="cpu", help="params/visual/<recipe>.yaml (default cpu)")
    ro.add_argument("--models", default=None,
                    help="folder holding vae/ (default: checkpoints/visual_<recipe>/pointmaze-<maze>)")
    ro.add_argument("--steps", type=int, default=None, help="Adam steps per MLP (default: the recipe's)")
    ro.add_argument("--root", default=None, help="dataset cache root (default: $MCTD_CACHE or ~/.cache/mctd)")
    t = sub.add_parser("train", help="train (or resume) a denoiser from a preset", parents=[on_device])
    t.add_argument("--preset", required=True)
    t.add_argument("--task", required=True)
    t.add_argument("--out", required=True)
    t.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a preset value")
    t.add_argument("--minutes", type=float, default=None, help="stop (resumably) after this many minutes")
    t.add_argument("--stop-at", type=int, default=None, metavar="STEP",
                   help="stop (resumably) once the run reaches this step (before the preset's train.stop_at or train.steps)")
    t.add_argument("--init-root", default=None, metavar="DIR",
                   help="root holding <init_from preset>/<task>/, the checkpoint train.init_from starts from "
                        "(default: the committed checkpoints/)")
    t.add_argument("--root", default=None, help="dataset cache root (default: $MCTD_CACHE or ~/.cache/mctd)")
    pf = sub.add_parser("performer", help="train (or resume) a DQL performer: the cubes' on play data, the ant's on "
                                          "navigate data")
    pf.add_argument("--recipe", default="cpu", help="a recipe of params/performers/ (paper, cpu, small)")
    pf.add_argument("--cubes", default=None, help="the play data it learns from: single, double, triple, quadruple")
    pf.add_argument("--ant", default=None, metavar="MAZE",
                    help="instead: the ant performer, on this maze's navigate data (medium, large, giant; give --expert)")
    pf.add_argument("--expert", default=None, metavar="DIR", help="--ant: the ant expert whose data it learns from")
    pf.add_argument("--out", required=True)
    pf.add_argument("--episodes", type=int, default=None,
                    help="play-data episodes (default: the recipe's size; e.g. 1000, OGBench's single-cube size)")
    pf.add_argument("--minutes", type=float, default=None, help="stop (resumably) after this many minutes")
    pf.add_argument("--evaluate", action="store_true",
                    help="--ant: measure the trained performer in --out instead (held-out subgoals; the BFS oracle's "
                         "corridor as the plan on each task) into OUT/quality.json")
    pf.add_argument("--root", default=None, help="dataset cache root (default: $MCTD_CACHE or ~/.cache/mctd)")
    ex = sub.add_parser("expert", help="train (or resume) the ant expert: SAC on OGBench's online-ant-xy-v0")
    ex.add_argument("--out", required=True)
    ex.add_argument("--set", action="append", metavar="KEY=VALUE",
                    help="override a recipe value (mctd.expert.sac.SACConfig), e.g. train_steps=100000")
    ex.add_argument("--minutes", type=float, default=None, help="stop (resumably) after this many minutes")
    ex.add_argument("--stop-at", type=int, default=None, metavar="STEP", help="stop (resumably) at this step")
    ex.add_argument("--evaluate", action="store_true",
                    help="measure the trained expert instead (speed along its direction; the BFS oracle + expert "
                         "on each ant maze's 5 tasks) into DIR/quality.json")
    ex.add_argument("--export", default=None, metavar="DEST",
                    help="write the trained expert's actor (float16), config and log into DEST (to commit)")
    q = sub.add_parser("quality", help="sample-quality gate of a checkpoint", parents=[on_device])
    q.add_argument("checkpoint")
    q.add_argument("--samples", type=int, default=100)
    q.add_argument("--guidance-scale", type=float, default=1.0)
    q.add_argument("--figure", default=None, help="write a figure of a few samples here")
    q.add_argument("--json", default=None, help="write the report as JSON here")
    q.add_argument("--pyramid-slope", type=int, default=None,
                   help="level gap between adjacent tokens (default: the checkpoint's; release: 1)")
    q.add_argument("--eta", type=float, default=0.0,
                   help="DDIM eta: 0 deterministic (release), 1 fully stochastic (Diffuser's planners)")
    q.add_argument("--sampling-steps", type=int, default=None,
                   help="DDIM sampling steps K (default: the checkpoint's schedule.sampling_steps)")
    q.add_argument("--seed", type=int, default=0, help="seed of the sampling noise (starts are the tasks')")
    q.add_argument("--threads", type=int, default=1,
                   help="torch CPU threads (1: batch-50 sampling gains little from more beside other jobs)")
    ga = sub.add_parser("gate", help="the foundation gate: each maze's shipped checkpoint against its target",
                        parents=[on_device])
    ga.add_argument("--mazes", nargs="+", default=["medium", "large", "giant"])
    ga.add_argument("--samples", type=int, default=100)
    ga.add_argument("--eta", type=float, default=1.0, help="DDIM eta (1: where every gate checkpoint does best)")
    ga.add_argument("--out", default="figures/00_denoiser", help="gate.{csv,md}, figures and provenance go here")
    ga.add_argument("--threads", type=int, default=2)
    ga.add_argument("--seeds", nargs="+", type=int, default=None,
                    help="sampling seeds pooled per maze (default: mctd.sections.gate.GATE_SEEDS, 0-9)")
    ga.add_argument("--cache", default=None,
                    help="per-seed measurements kept here (default: <cache dir>/gate); runs sharing it resume")
    w = sub.add_parser("sweep", help="run (resuming) evaluation episodes into an episode store", parents=[on_device])
    w.add_argument("--preset", required=True)
    w.add_argument("--tasks", nargs="+", required=True, help="e.g. pointmaze-medium")
    w.add_argument("--methods", nargs="+", required=True)
    w.add_argument("--task-ids", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    w.add_argument("--seeds", nargs="+", type=int, default=list(range(10)))
    w.add_argument("--store", required=True, help="episode store (JSON lines), e.g. figures/01_maze/episodes.jsonl")
    w.add_argument("--set", action="append", metavar="METHOD.KEY=VALUE", help="override a planner parameter")
    w.add_argument("--setting", default=None, metavar="NAME",
                   help="a named setting of the tree planners (mctd.planners.registry.MCTD_SETTINGS: paper, tuned, "
                        "fast, algorithm1), under any --set")
    w.add_argument("--checkpoints", default=None,
                   help="checkpoint root holding <preset>/<task>/ (default: the committed checkpoints/)")
    w.add_argument("--performer-trials", type=int, default=None, metavar="N",
                   help="ant tasks: play each (task, seed) with performer trials 0 .. N-1 (Table 1's ant cells: 3; "
                        "mctd.eval.trials), each its own episode; the trials' common plans are made once")
    w.add_argument("--executor", default="sequential",
                   help="sequential (default: here, in order) or ray (Ray workers, mctd.eval.ray_pool)")
    w.add_argument("--address", default=None,
                   help="ray: the cluster to join (auto, HOST:6379, ray://HOST:10001; default: a local Ray instance)")
    w.add_argument("--workers", type=int, default=None,
                   help="ray: episode workers, one CPU each (default: every CPU of the cluster)")
    fa = sub.add_parser("failures", help="classify Table 1's failed MCTD episodes, both MCTD columns (re-run with plans kept)",
                        parents=[on_device])
    fa.add_argument("--preset", required=True)
    fa.add_argument("--mazes", nargs="+", default=["medium", "large", "giant"])
    fa.add_argument("--task-ids", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    fa.add_argument("--seeds", nargs="+", type=int, default=list(range(10)))
    fa.add_argument("--out", required=True, help="the folder whose episodes.jsonl holds the table's episodes")
    fa.add_argument("--set", action="append", metavar="METHOD.KEY=VALUE",
                    help="planner overrides on top of the columns' own (e.g. mctd.max_search=100)")
    fa.add_argument("--baselines", action="store_true",
                    help="the Diffuser, Diffuser-Replanning and Diffusion Forcing columns instead (table baseline_failures)")
    c = sub.add_parser("convert", help="rewrite a checkpoint's weights at another precision (to commit it)")
    c.add_argument("checkpoint")
    c.add_argument("--dtype", default="float16", help="float16 (half the size) or float32")
    args = parser.parse_args(argv)
    try:  # each command imports what it needs (torch, environments) only when it runs
        if getattr(args, "device", None):
            from mctd import devices

            devices.use(args.device)  # an unknown or absent device exits 2 before any work

        if args.command == "generate":
            from mctd.tasks import antmaze_data, cube_data, pointmaze_data

            policy = None
            if any(name.startswith("antmaze-") for name in args.mazes):
                from mctd.expert.evaluation import expert_policy

                for name in args.mazes:  # every name checked before an hour of rollouts
                    if name.startswith("antmaze-") and name.removeprefix("antmaze-") not in antmaze_data.ANT_MAZES:
                        raise choice("ant maze", name, [f"antmaze-{m}" for m in antmaze_data.ANT_MAZES])
                if not args.expert or not (Path(args.expert) / "actor.safetensors").exists():
                    raise ConfigError(f"ant mazes need --expert DIR holding a trained expert's actor.safetensors "
                                      f"(python -m mctd expert --out DIR); got {args.expert!r}")
                policy, weights = expert_policy(Path(args.expert))
            for name in args.mazes:
                for split in args.splits:
                    if name.startswith("antmaze-"):
                        rec = antmaze_data.recipe(name.removeprefix("antmaze-"), weights, args.episodes, split=split)
                        print(antmaze_data.generate(rec, policy, args.root), flush=True)
                    elif name.startswith("cube-"):
                        rec = cube_data.recipe(name.removeprefix("cube-"), args.size, split=split)
                        print(cube_data.generate(rec, args.root), flush=True)
                    else:
                        rec = pointmaze_data.recipe(name, args.dataset, split=split)
                        print(pointmaze_data.generate(rec, args.root), flush=True)
        elif args.command == "sprites":
            from mctd.tasks.visual_frames import SPRITES, BallCompositor, MujocoFrames, fidelity, \
                probe_positions
            from mctd.visual.models import VISUAL_MAZES

            for maze in args.mazes:  # every name checked before minutes of rendering
                if maze not in VISUAL_MAZES:
                    raise choice("visual maze", maze, VISUAL_MAZES)
            for maze in args.mazes:
                out = Path(args.out or SPRITES) / f"pointmaze-{maze}.npz"
                if args.check:
                    compositor = BallCompositor.load(maze, out)
                else:
                    compositor = BallCompositor.build(maze)
                    compositor.save(out)
                reference = MujocoFrames(maze)
                report = fidelity(compositor, reference, probe_positions(reference.env.unwrapped.maze_map, args.probes))
                print(f"pointmaze-{maze}: " + json.dumps({k: round(v, 4) for k, v in report.items()}), flush=True)
        elif args.command == "vae":
            from mctd.tasks import pointmaze_data
            from mctd.tasks.visual_frames import BallCompositor
            from mctd.visual.models import VISUAL_MAZES, read_recipe
            from mctd.visual.training import export_vae, train_vae

            if args.maze not in VISUAL_MAZES:
                raise choice("visual maze", args.maze, VISUAL_MAZES)
            if args.steps is not None and args.steps < 1:
                raise ConfigError(f"--steps must be >= 1, got {args.steps}")
            vae_cfg, train, _, episodes = read_recipe(args.recipe)
            if args.steps is not None:
                train.steps = args.steps
            rec = pointmaze_data.recipe(args.maze, episodes=episodes)
            positions = pointmaze_data.load_or_generate(rec, args.root)["observations"][..., :2]
            cfg = train_vae(positions, BallCompositor.for_maze(args.maze), Path(args.out), vae_cfg, train, data=rec,
                            time_limit=args.minutes * 60 if args.minutes else None)
            print(f"step {cfg['step']} of {train.steps}, {cfg['train_seconds']} s trained, in {args.out}")
            if args.export and cfg["step"] >= train.steps:
                print(f"exported to {export_vae(Path(args.out), Path(args.export))}")
        elif args.command == "readouts":
            from mctd.checkpoints import fit_visual_readouts
            from mctd.visual.models import maze_dir, models_root, read_recipe

            if args.steps is not None and args.steps < 1:
                raise ConfigError(f"--steps must be >= 1, got {args.steps}")
            _, _, cfg, episodes = read_recipe(args.recipe)
            if args.steps is not None:
                cfg.steps = args.steps
            out = Path(args.models) if args.models else maze_dir(args.maze, models_root(args.recipe))
            if out.parent.name.startswith("visual_") and out.parent.name != f"visual_{args.recipe}":
                raise ConfigError(f"--models {out} holds recipe {out.parent.name.removeprefix('visual_')!r}'s models, "
                                  f"not --recipe {args.recipe!r}'s: give --recipe {out.parent.name.removeprefix('visual_')}")
            print(json.dumps(fit_visual_readouts(args.maze, out, cfg, episodes, args.root, progress=True), indent=1))
        elif args.command == "train":
            from mctd.checkpoints import train_checkpoint

            preset = load_preset(args.preset, _overrides(args.set))
            if args.stop_at is not None and args.stop_at < 1:
                raise ConfigError(f"--stop-at must be a step >= 1, got {args.stop_at}")
            seconds = args.minutes * 60 if args.minutes else None
            cfg = train_checkpoint(preset, args.task, Path(args.out), args.root, max_steps=args.stop_at,
                                   time_limit=seconds, init_root=Path(args.init_root) if args.init_root else None,
                                   device=args.device)
            print(f"step {cfg['step']} of {preset.train.last_step(args.task)}, {cfg['train_seconds']} s trained, in {args.out}")
        elif args.command == "performer":
            from mctd.performer.training import train_ant_performer, train_performer

            seconds = args.minutes * 60 if args.minutes else None
            if (args.cubes is None) == (args.ant is None):
                raise ConfigError("give --cubes COUNT (the cube performer) or --ant MAZE (the ant performer), one of them")
            if args.ant is not None:
                from mctd.expert.evaluation import expert_policy
                from mctd.tasks.antmaze_data import ANT_MAZES

                if args.ant not in ANT_MAZES:
                    raise choice("ant maze", args.ant, ANT_MAZES)
                if not args.expert or not (Path(args.expert) / "actor.safetensors").exists():
                    raise ConfigError(f"--ant needs --expert DIR holding a trained expert's actor.safetensors; "
                                      f"got {args.expert!r}")
                if args.evaluate:
                    from mctd.io import write_json
                    from mctd.eval.ant_performer import performer_report

                    report = performer_report(Path(args.out), expert_policy(Path(args.expert)), args.root, progress=True,
                                              maze=args.ant)
                    write_json(Path(args.out) / "quality.json", report)
                    print(json.dumps({k: v for k, v in report.items() if k != "validation"}))
                    return 0
                cfg = train_ant_performer(args.recipe, args.ant, expert_policy(Path(args.expert)), Path(args.out),
                                          args.root, episodes=args.episodes, time_limit=seconds)
            else:
                if args.evaluate:
                    raise ConfigError("--evaluate measures an ant performer (give --ant MAZE); the cube performers "
                                      "are measured by notebook 02")
                cfg = train_performer(args.recipe, args.cubes, Path(args.out), args.root, episodes=args.episodes,
                                      time_limit=seconds)
            print(f"step {cfg['step']} of {cfg['train']['steps']}, {cfg['train_seconds']} s trained, in {args.out}")
        elif args.command == "expert":
            from mctd.expert.sac import recipe_with
            from mctd.expert.training import train_expert

            if args.export:
                from mctd.expert.training import export_expert

                print(f"expert exported to {export_expert(Path(args.out), Path(args.export))}")
                return 0
            if args.evaluate:
                from mctd.expert.evaluation import direction_speed, expert_policy, load_actor
                from mctd.io import write_json
                from mctd.tasks.antmaze_data import ANT_MAZES, oracle_reach

                policy, weights = expert_policy(Path(args.out))
                report = dict(weights=weights, direction_speed=direction_speed(load_actor(Path(args.out))),
                              oracle_reach={m: oracle_reach(m, policy, max_steps=1500 if m == "giant" else 1000)
                                            for m in ANT_MAZES})
                write_json(Path(args.out) / "quality.json", report)
                print(json.dumps(report))
                return 0
            recipe = recipe_with(_overrides(args.set))
            cfg = train_expert(Path(args.out), recipe, minutes=args.minutes, stop_at=args.stop_at)
            print(f"step {cfg['step']} of {recipe.train_steps}, {cfg['train_seconds']} s trained, in {args.out}")
        elif args.command == "sweep":
            from mctd.eval.store import EpisodeStore
            from mctd.eval.sweep import check_sweep, method_variants, missing_models, run_sweep
            from mctd.eval.trials import trial_columns

            from mctd.planners.registry import setting_overrides

            from mctd.eval.executor import Executor

            check_sweep(args.preset, args.tasks, args.methods, args.seeds, args.task_ids)  # before the store is opened
            executor = Executor(args.executor, args.address, args.workers)
            overrides = setting_overrides(args.setting, args.methods, _method_overrides(args.set))
            root = Path(args.checkpoints) if args.checkpoints else None
            variants = method_variants(args.methods, overrides)
            if args.performer_trials is not None:
                if args.performer_trials < 1:
                    raise ConfigError(f"--performer-trials must be >= 1, got {args.performer_trials}")
                variants = trial_columns(variants, args.performer_trials)
            records = run_sweep(EpisodeStore(Path(args.store)), args.preset, args.tasks, args.methods,
                                args.task_ids, args.seeds, checkpoints_root=root, variants=variants, executor=executor)
            done = sum(r["success"] for r in records)
            print(f"{len(records)} episodes, {done:.0f} successes, in {args.store}")
            if missing := missing_models(args.preset, args.tasks, args.methods, root):
                print(f"error: skipped for want of a checkpoint: {', '.join(missing)}", file=sys.stderr)
                return 1
        elif args.command == "failures":
            from mctd.eval.failures import NO_GOAL_SPLIT
            from mctd.sections.maze_failures import baseline_columns, failure_section

            overrides = _method_overrides(args.set)
            baselines = dict(columns=baseline_columns(overrides), table="baseline_failures") if args.baselines else {}
            for r in failure_section(args.preset, args.mazes, args.task_ids, args.seeds, Path(args.out), overrides,
                                     **baselines):
                of = "no_goal_plan failures" if r["metric"] in NO_GOAL_SPLIT else "failures"
                print(f"{r['task']} {r['method']}: {r['metric']} {r['mean']:.0%} of {r['n']} {of}")
        elif args.command == "convert":
            from mctd.diffusion.checkpoint import convert_weights

            size = convert_weights(Path(args.checkpoint), args.dtype)
            print(f"{args.checkpoint}/model.safetensors: {args.dtype}, {size / 2**20:.1f} MiB")
        elif args.command == "gate":
            import torch

            from mctd.sections.gate import GATE_CHECKPOINTS, GATE_SEEDS, gate_section

            torch.set_num_threads(args.threads)  # gate_section refuses a maze without a gate checkpoint
            _, verdicts = gate_section({m: GATE_CHECKPOINTS.get(m) for m in args.mazes}, args.samples, Path(args.out),
                                       eta=args.eta, seeds=args.seeds or GATE_SEEDS,
                                       cache=Path(args.cache) if args.cache else None)
            for v in verdicts:
                per_seed = " ".join(f"{x:.0%}" for x in v["valid_per_seed"])
                print(f"{v['maze']}: {v['preset']} step {v['step']}, eta {v['eta']:g}: {v['valid']:.1%} valid over "
                      f"{len(v['seeds'])} x {v['samples']} plans (target {v['target']:.0%}, "
                      f"{'met' if v['met'] else 'NOT met'}; per seed {per_seed}; wall-free "
                      f"{v['wall_free']:.1%}, shallow wall touches {v['shallow_touch']:.1%})")
        elif args.command == "quality":
            import torch

            from mctd.eval.quality_report import run_quality

            torch.set_num_threads(args.threads)
            report = run_quality(Path(args.checkpoint), args.samples, args.guidance_scale, args.figure, args.json,
                                 pyramid_slope=args.pyramid_slope, eta=args.eta,
                                 sampling_steps=args.sampling_steps, seed=args.seed)
            print(json.dumps(report, indent=2))
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
