# diffuser_small: Diffuser's temporal U-Net at toy size; seconds, for tests and small-mode notebooks.
denoiser: {architecture: unet, channels: [8, 16, 32], kernel_size: 5, time_embed_dim: 16}
data: {frame_stride: 5, frame_stack: 1, episodes: 20}
visual: {recipe: small}      # visual-maze plans run with small mode's perception models (params/visual/small.yaml)
schedule: {beta_schedule: cosine, timesteps: 100, sampling_steps: 10, stabilization_step: 0}
train: {steps: 60, batch_size: 16, lr: 1.0e-3, warmup_steps: 0, noise_levels: shared, loss_weighting: uniform,
        ema_decay: 0.0, checkpoint_every: 30, log_every: 10, threads: 1}
# Cube tasks plan with their own cpu-sized models.
tasks: {cube-single: diffuser_cube_small, cube-double: diffuser_cube_small, cube-triple: diffuser_cube_small, cube-quadruple: diffuser_cube_small}
