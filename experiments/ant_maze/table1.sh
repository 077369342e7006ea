#!/usr/bin/env bash
# Table 1's ant rows (queues A, B) and the goal-inpainting table's (C: its two inpainting columns; its
# others are Table 1's episodes) (mctd.sections.maze.ANT_TABLES: the point tables' columns, 3 performer
# trials each) run outside the notebook, straight into notebook 01's store (a trial is the task setting
# performer_trial, so every trial is its own episode key, the key the notebook's cells look up).
# Two queues side by side, one core each; each resumes. Then
#   papermill --cwd notebooks notebooks/01_maze.ipynb figures/01_maze.ipynb -p publish true
# tabulates them. Needs the ant's performer (checkpoints/performer_cpu/antmaze-MAZE) and planners
# (checkpoints/cpu/antmaze-MAZE, checkpoints/diffuser_cpu/antmaze-MAZE) committed.
# Run from the repository root: ANT="antmaze-medium" SEEDS="0 1 2" bash experiments/ant_maze/table1.sh A|A1|B|B1|C
set -euo pipefail
store=figures/01_maze/episodes.jsonl
tasks=${ANT:-antmaze-medium}
seeds=${SEEDS:-"0 1 2 3 4 5 6 7 8 9"}
sweep() {  # sweep METHOD [more sweep arguments]: the column's three performer trials (their common plans made once)
  python -m mctd sweep --preset cpu --methods "$1" --tasks $tasks --seeds $seeds --performer-trials 3 "${@:2}" \
    --store "$store"
}
a1() {  # queue A's columns that need no Diffuser twin
  sweep mctd
  sweep diffusion_forcing
}
b1() {  # queue B's columns that need no Diffuser twin
  sweep mctd --setting tuned
  sweep parallel_mctd --setting fast
  sweep diffusion_forcing --set diffusion_forcing.eta=1.0   # "Diffusion Forcing (tuned)"
}
case "${1:?usage: table1.sh A|A1|B|B1|C}" in
  A) a1
     sweep diffuser
     sweep diffuser_replanning ;;
  A1) a1 ;;
  B) b1
     sweep diffuser_random_search ;;
  B1) b1 ;;
  C) sweep diffuser_inpainting
     sweep diffuser_inpainting_replanning ;;
  *) echo "QUEUE must be A, A1, B, B1 or C, got '$1'" >&2; exit 2 ;;
esac
