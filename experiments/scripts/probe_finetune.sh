#!/usr/bin/env bash
# A lever probe that continues the committed cpu medium checkpoint (step 15000, its optimiser and EMA
# state included) to STEPS with overrides, then runs the sample-quality gate. Two probes that differ
# only in their overrides measure a lever at equal training, from the same starting point.
# Usage: experiments/scripts/probe_finetune.sh NAME STEPS [--set section.key=value ...]
set -euo pipefail
name=$1; steps=$2; shift 2
out=runs/probes/$name
if [ ! -f "$out/train_state.pt" ]; then mkdir -p "$out"; cp checkpoints/cpu/pointmaze-medium/* "$out/"; fi
.venv/bin/python -m mctd train --preset cpu --task pointmaze-medium --out "$out" --set train.steps="$steps" "$@"
.venv/bin/python -m mctd quality "$out" --samples 100 --json "$out/quality.json" --figure "$out/samples.png"
