# diffuser_cube_cpu: the cubes' Diffuser twin of cube_cpu: diffuser_cpu's U-Net (the paper's
# Diffuser on every 5th frame) on the same cpu-sized play datasets. diffuser_cpu plans every cube
# task with it (its tasks: mapping).
base: diffuser_cpu
data: {size: cpu}
# The committed runs were time-boxed (experiments/cubes/README.md); they stopped at these steps of
# diffuser_cpu's 20k-step schedule.
train: {stop_at: {cube-single: 3436, cube-double: 2365, cube-triple: 2592, cube-quadruple: 2485}}
