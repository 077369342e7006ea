# small: seconds on a laptop CPU; for tests, CI and notebooks in small mode. The real code path with
# tiny numbers: a tiny dataset, a tiny transformer and a few hundred steps. Its plans are not good.
denoiser: {d_model: 32, layers: 2, heads: 2, feedforward: 64, level_embed_dim: 16}
data: {frame_stride: 5, frame_stack: 10, episodes: 20}
schedule: {beta_schedule: linear, timesteps: 1000, sampling_steps: 20, stabilization_step: 10}
train: {steps: 60, batch_size: 32, warmup_steps: 10, lr: 1.0e-3, checkpoint_every: 30, log_every: 10, threads: 1}
performer: {recipe: small}   # cube plans (cube_small inherits it) run with small mode's performer
visual: {recipe: small}      # visual-maze plans run with small mode's perception models (params/visual/small.yaml)
# Cube tasks plan with their own cpu-sized models.
tasks: {cube-single: cube_small, cube-double: cube_small, cube-triple: cube_small, cube-quadruple: cube_small}
