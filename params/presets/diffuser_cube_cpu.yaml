# diffuser_cube_cpu: the cubes' Diffuser twin of cube_cpu: diffuser_cpu's U-Net (the paper's
# Diffuser on every 5th frame) on the same cpu-sized play datasets. diffuser_cpu plans every cube
# task with it (its tasks: mapping).
base: diffuser_cpu
data: {size: cpu}
