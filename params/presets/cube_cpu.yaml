# cube_cpu: the cubes' Diffusion-Forcing planner (paper Sec. 5.3) on our CPUs: the cpu preset's
# transformer (4 layers, d 128, sparse frames every 5 env steps, 10 frames per token) on cube
# positions (3 per cube), trained on our cpu-sized play datasets (mctd.tasks.cube_data.CUBES:
# 300 / 300 / 600 / 800 episodes instead of OGBench's 1000 / 1000 / 3000 / 5000). The `cpu` preset
# plans every cube task with it (its tasks: mapping).
base: cpu
data: {size: cpu}
# cube-single's committed run was time-boxed at step 5734 (experiments/cubes/README.md).
train: {steps: 8000, stop_at: {cube-single: 5734}}
