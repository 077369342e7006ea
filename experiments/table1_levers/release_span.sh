#!/usr/bin/env bash
# Table 1's columns (mctd.sections.maze.MAZE_TABLES) at the release's start span of J (2 planned
# frames = 10 env steps; `--set METHOD.start_frames=2`), straight into the notebook's store: each
# episode is keyed by its span, so these were kept beside the 10-frame cells; since issue 42's flip the
# point maze's default span is the release's, and these are the cells its tables count. Two queues
# side by side (one core each); each resumes. Giant's Diffusion Forcing columns run seed 0 here; their
# later seeds ran as plain sweeps (docs/results.md, Table 1's 2026-12-24 block; ~1-1.5 min an episode).
# C: the goal-inpainting table's two inpainting columns (its others are Table 1's episodes) and the stitch
# table's columns (5 seeds, as committed at the 10-frame span), so that no point-maze table loses its
# cells when the default span flips.
# F: Table 1's failed episodes at span 2 re-run and classified (`python -m mctd failures`, both MCTD columns and
# the baselines) into the notebook's failures.jsonl; the tables go to a scratch folder (01 writes them at the flip).
# Compare: python experiments/table1_levers/start_span.py
# Run from the repository root: bash experiments/table1_levers/release_span.sh A|B|C|F
set -euo pipefail
store=figures/01_maze/episodes.jsonl
mazes="pointmaze-medium pointmaze-large pointmaze-giant"
sweep() {  # sweep METHOD TASKS [more sweep arguments]
  local method=$1 tasks=$2; shift 2
  python -m mctd sweep --preset cpu --methods "$method" --tasks $tasks --set "$method.start_frames=2" "$@" --store "$store"
}
case "${1:?usage: release_span.sh A|B|C|F}" in
  A) sweep diffuser "$mazes"
     sweep mctd "$mazes"
     sweep mctd "$mazes" --setting tuned
     sweep parallel_mctd "$mazes" --setting fast
     sweep diffusion_forcing "pointmaze-medium pointmaze-large"
     sweep diffusion_forcing pointmaze-giant --seeds 0 ;;
  B) sweep diffuser_replanning "$mazes"
     sweep diffuser_random_search "$mazes"
     sweep diffusion_forcing "pointmaze-medium pointmaze-large" --set diffusion_forcing.eta=1.0
     sweep diffusion_forcing pointmaze-giant --seeds 0 --set diffusion_forcing.eta=1.0 ;;
  C) sweep diffuser_inpainting "$mazes"
     sweep diffuser_inpainting_replanning "$mazes"
     for method in diffuser_replanning diffusion_forcing mctd_replanning; do
       sweep "$method" "pointmaze-medium-stitch pointmaze-large-stitch" --seeds 0 1 2 3 4
     done ;;
  F) scratch=$(mktemp -d); trap 'rm -rf "$scratch"' EXIT   # links to 01's two stores; the tables land here
     ln -s "$PWD/$store" "$PWD/$(dirname "$store")/failures.jsonl" "$scratch"/
     python -m mctd failures --preset cpu --out "$scratch" --mazes medium large --baselines \
       --set diffuser.start_frames=2 --set diffuser_replanning.start_frames=2 --set diffusion_forcing.start_frames=2
     python -m mctd failures --preset cpu --out "$scratch" --set mctd.start_frames=2 ;;
  *) echo "QUEUE must be A, B, C or F, got '$1'" >&2; exit 2 ;;
esac
