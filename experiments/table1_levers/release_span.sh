#!/usr/bin/env bash
# Table 1's columns (mctd.sections.maze.MAZE_TABLES) at the release's start span of J (2 planned
# frames = 10 env steps; `--set METHOD.start_frames=2`), straight into the notebook's store: each
# episode is keyed by its span, so these are kept beside the 10-frame cells and counted once the
# point maze's default span is the release's. Two queues side by side (one core each); each resumes.
# Giant's Diffusion Forcing columns run seed 0 only, as Table 1's do (~3-8 min an episode here).
# Compare: python experiments/table1_levers/start_span.py
# Run from the repository root: bash experiments/table1_levers/release_span.sh A|B
set -euo pipefail
store=figures/01_maze/episodes.jsonl
mazes="pointmaze-medium pointmaze-large pointmaze-giant"
sweep() {  # sweep METHOD TASKS [more sweep arguments]
  local method=$1 tasks=$2; shift 2
  python -m mctd sweep --preset cpu --methods "$method" --tasks $tasks --set "$method.start_frames=2" "$@" --store "$store"
}
case "${1:?usage: release_span.sh A|B}" in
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
esac
