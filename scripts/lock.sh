#!/usr/bin/env bash
# Regenerate environment.lock from pyproject.toml (Linux x86_64, Python 3.11).
# torch's CUDA-only dependencies are left out: pip then takes torch==2.13.0's CPU wheel with its
# own platform dependencies, and a CPU machine downloads no nvidia-* package.
set -euo pipefail
cd "$(dirname "$0")/.."
skip=(triton cuda-bindings cuda-pathfinder cuda-toolkit)
nv=$(uv pip compile pyproject.toml --python-version 3.11 --python-platform x86_64-unknown-linux-gnu -q \
     | grep -oE '^nvidia-[a-z0-9-]+' | sort -u)
args=()
for p in "${skip[@]}" $nv; do args+=(--no-emit-package "$p"); done
uv pip compile pyproject.toml --python-version 3.11 --python-platform x86_64-unknown-linux-gnu \
  --custom-compile-command "bash scripts/lock.sh" "${args[@]}" -o environment.lock
