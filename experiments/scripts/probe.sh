#!/usr/bin/env bash
# A lever probe for the cpu preset: train for N minutes with overrides, then run the sample-quality gate.
# Usage: experiments/scripts/probe.sh NAME MINUTES [--set section.key=value ...]
set -euo pipefail
name=$1; minutes=$2; shift 2
out=runs/probes/$name
mkdir -p "$out"
.venv/bin/python -m mctd train --preset cpu --task pointmaze-medium --out "$out" --minutes "$minutes" "$@"
.venv/bin/python -m mctd quality "$out" --samples 100 --json "$out/quality.json" --figure "$out/samples.png"
