"""The cube performer: a goal-conditioned value-learning policy that executes planned cube positions."""
