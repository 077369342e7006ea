#!/usr/bin/env bash
# Lever 2 for large's planner, whole chain (issue 37), after `kl_roughness.py large 2 20000` trained the VAE at
# KL weight 2 (runs/kl_roughness/large_b2): that VAE exported into a perception-model root of its own (runs/kl2/visual_cpu/), the
# readouts fitted on its latents (the cpu recipe's), then large's U-Net planner (cpu_unet, 12k steps) on
# them, then its unguided plans against the data's steps. Each stage resumes; rerun to continue.
# Run from the repository root: bash experiments/visual_maze/kl2_chain.sh
set -euo pipefail
root=runs/kl2 dir=runs/kl2/visual_cpu/pointmaze-large
[[ -f $dir/vae/config.json ]] || python -c "from mctd.visual.training import export_vae; export_vae('runs/kl_roughness/large_b2', '$dir/vae')"
python -c "import sys; from mctd.visual.models import readouts_stale; sys.exit(0 if readouts_stale('$dir') else 1)" \
  && python -m mctd readouts --maze large --models "$dir"
python -m mctd train --preset cpu_unet --task visual-pointmaze-large --out "$root/cpu_unet/visual-pointmaze-large" --init-root "$root"
python experiments/visual_maze/plan_steps.py large cpu_unet "$root"
