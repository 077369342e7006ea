# diffuser_cpu: the paper's Diffuser on the cpu preset's sparse plans (every 5th frame), so both
# families plan the same states: the paper's model and training budget (batch 32, 20k steps) fit
# our CPUs; 50 DDIM sampling steps (eta 1) instead of 256 keep one plan under a second.
# Everything else is diffuser_paper's.
base: diffuser_paper
data: {frame_stride: 5}
schedule: {sampling_steps: 50}
# Cube tasks plan with their own cpu-sized models.
tasks: {cube-single: diffuser_cube_cpu, cube-double: diffuser_cube_cpu, cube-triple: diffuser_cube_cpu, cube-quadruple: diffuser_cube_cpu}
