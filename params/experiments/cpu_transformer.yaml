# cpu_transformer (experiment): the `cpu` recipe without its `tasks:` mapping, so that on giant it names
# the Diffusion-Forcing transformer (step 12822) instead of the U-Net; a candidate of
# experiments/planning_speed/ (its checkpoint is restored there from git history, not tracked).
base: cpu
