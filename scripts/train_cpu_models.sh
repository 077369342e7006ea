#!/usr/bin/env bash
# Retrain every committed checkpoint from scratch, one command per stage (`make models`).
#
# Each stage writes runs/models/<preset>/<task>/ and resumes there if it was stopped (rerun this
# script: finished stages return at once). A stage whose preset names `train.init_from` starts from
# the previous stage's output under runs/models/, by the preset's `train.init_mode`: `resume`
# (that run's optimiser, EMA, RNG and step, continued) or `warm_start` (its weights, a fresh
# optimiser). To use a retrained model, copy its directory over checkpoints/<preset>/<task>/.
#
# Cost on our 2-core CPU (one core per stage): cpu ~1.5 h per task, diffuser_cpu ~1 h per task,
# diffuser_paper ~5 h per task (0.87 s a step, dense 500-frame plans), the U-Net chain ~1 h per 12k steps; the giant U-Net recipe (6 stages, 80k steps) ~14 h; cubes: see below.
# Usage: bash scripts/train_cpu_models.sh [STAGE_FILTER]   (e.g. "giant" runs only giant stages)
set -euo pipefail
cd "$(dirname "$0")/.."
out=runs/models
filter=${1:-}

stage() {  # stage PRESET TASK [extra train args]
  local preset=$1 task=$2
  shift 2
  [[ -n "$filter" && "$preset $task" != *"$filter"* ]] && return 0
  echo "== $preset $task"
  python -m mctd train --preset "$preset" --task "$task" --out "$out/$preset/$task" --init-root "$out" "$@"
}

performer() {  # performer RECIPE CUBES: the cube performer trained on that cube count's play data
  local recipe=$1 cubes=$2
  [[ -n "$filter" && "performer_$recipe cube-$cubes" != *"$filter"* ]] && return 0
  echo "== performer_$recipe cube-$cubes"
  python -m mctd performer --recipe "$recipe" --cubes "$cubes" --out "$out/performer_$recipe/cube-$cubes"
}

expert() {  # the ant expert (SAC, OGBench's recipe: ~2.5 h on one core), then its committed form
  [[ -n "$filter" && "ant_expert" != *"$filter"* ]] && return 0
  echo "== ant_expert"
  python -m mctd expert --out "$out/ant_expert_run"
  python -m mctd expert --out "$out/ant_expert_run" --export "$out/ant_expert"
}

ant_performer() {  # ant_performer RECIPE MAZE: the ant performer on that maze's navigate data (the expert's)
  local recipe=$1 maze=$2
  [[ -n "$filter" && "performer_$recipe antmaze-$maze" != *"$filter"* ]] && return 0
  echo "== performer_$recipe antmaze-$maze"
  python -m mctd performer --recipe "$recipe" --ant "$maze" --expert checkpoints/ant_expert \
    --out "$out/performer_$recipe/antmaze-$maze"
}

visual() {  # visual RECIPE MAZE: the visual maze's perception models (params/visual/<recipe>.yaml): the VAE
  # (~1.3 h on one core for cpu's 20k steps), exported as committed, then the readouts fitted on its latents
  local recipe=$1 maze=$2 dir="$out/visual_$1/pointmaze-$2"
  [[ -n "$filter" && "visual_$recipe pointmaze-$maze" != *"$filter"* ]] && return 0
  echo "== visual_$recipe pointmaze-$maze"
  python -m mctd vae --maze "$maze" --recipe "$recipe" --out "$out/visual_${recipe}_vae_run/pointmaze-$maze" \
    --export "$dir/vae"
  python -c "import sys; from mctd.visual.models import readouts_stale; sys.exit(0 if readouts_stale('$dir') else 1)" \
    && python -m mctd readouts --maze "$maze" --recipe "$recipe" --models "$dir"
  true
}

# The Diffusion-Forcing transformer (`cpu`): the planning model on medium, large and the stitch sets.
for task in pointmaze-medium pointmaze-large pointmaze-medium-stitch pointmaze-large-stitch; do
  stage cpu "$task"
done
# Diffuser twins (`diffuser_cpu`) on every point-maze dataset.
for task in pointmaze-medium pointmaze-large pointmaze-giant pointmaze-medium-stitch pointmaze-large-stitch; do
  stage diffuser_cpu "$task"
done
# The paper's own Diffuser (`diffuser_paper`: dense plans, the appendix's budget) on medium and large,
# the check of the point-maze pipeline (01_maze "The paper's own Diffuser").
for task in pointmaze-medium pointmaze-large; do
  stage diffuser_paper "$task"
done
# The Diffusion-Forcing U-Net: stage 1 (12k steps) on every maze; stage 2 resumes it to 24k steps
# (medium's gate checkpoint); large goes on to 36k (large's gate checkpoint).
for task in pointmaze-medium pointmaze-large pointmaze-giant; do
  stage cpu_unet "$task"
  stage cpu_unet_long "$task"
done
stage cpu_unet_36k pointmaze-large
# Giant's U-Net (the `cpu` planning model on giant and its gate checkpoint): from 24k steps, a warm
# start with a nearly clean context token to 46k, resumed to 70k, then a warm start at a constant low
# learning rate with a long EMA and min-SNR clip 100, stopped at step 80454 as the committed run was
# (each stage's preset holds its whole recipe: steps, warm start, stop).
stage cpu_unet_long_clean_context pointmaze-giant
stage cpu_unet_long_clean_context_70k pointmaze-giant
stage cpu_unet_low_lr_ema_snr100 pointmaze-giant
# Cubes (02_cubes): each cube count's cpu-sized play data is generated on first use (resumable;
# mctd.tasks.cube_data), then its planner (cube_cpu), its Diffuser twin (diffuser_cube_cpu) and its
# performer (a DQL policy, params/performers/cpu.yaml).
for cubes in single double triple quadruple; do
  stage cube_cpu "cube-$cubes"
  stage diffuser_cube_cpu "cube-$cubes"
  performer cpu "$cubes"
done
# The visual point maze (03_visual_maze): each maze's perception models, then its planner and Diffuser
# twin (diffuser_cpu) trained on their latents. Both mazes plan with the U-Net (cpu's tasks mapping):
# the transformer's latent plans leap between its tokens (`train --preset cpu --task
# visual-pointmaze-medium` still trains it; docs/visual-maze.md "Planning").
for maze in medium large; do
  visual cpu "$maze"
  stage cpu_unet "visual-pointmaze-$maze"
  stage diffuser_cpu "visual-pointmaze-$maze"
done
# The ant maze's expert (checkpoints/ant_expert/: the source of the ant datasets), then per maze its
# performer and planners on the committed expert's navigate data (generated on first use, ~1 CPU-hour a maze).
expert
for maze in medium large giant; do
  ant_performer cpu "$maze"
  stage cpu "antmaze-$maze"
  stage diffuser_cpu "antmaze-$maze"
done
echo "models in $out/"
