#!/usr/bin/env bash
# Give the notebooks' committed stores the episodes that were run outside them with identical
# parameters (identical keys), so their tables count them:
# - this experiment's giant U-Net episodes are 05_ablations' ddim_eta cells "early stop on
#   simulation, eta=0/1" on giant with the canonical model;
# - Table 1's giant Diffusion Forcing and MCTD cells with the canonical model, run in the background
#   into runs/table1_giant/ by
#     python -m mctd sweep --preset cpu --tasks pointmaze-giant --methods diffusion_forcing --seeds 0 --store runs/table1_giant/df.jsonl
#     python -m mctd sweep --preset cpu --tasks pointmaze-giant --methods mctd --seeds 0 --store runs/table1_giant/mctd.jsonl (and --seeds 1 into mctd_b.jsonl)
# Records already in a store are kept; only missing keys are appended.
set -euo pipefail
cd "$(dirname "$0")/../.."
python - <<'PY'
from pathlib import Path
from mctd.notebook import seed_store

merges = [(p, Path("figures/05_ablations/episodes.jsonl"))
          for p in sorted(Path("experiments/canonical_model/stores").glob("cpu_unet_low_lr_ema_snr100*.jsonl"))]
merges += [(Path("runs/table1_giant") / f, Path("figures/01_maze/episodes.jsonl")) for f in ("df.jsonl", "mctd.jsonl", "mctd_b.jsonl")]
for source, target in merges:
    print(f"{source} -> {target}: {seed_store(source, target)} episodes added")
PY
