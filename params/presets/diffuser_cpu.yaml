# diffuser_cpu: the paper's Diffuser on the cpu preset's sparse plans (every 5th frame), so both
# families plan the same states: the paper's model and training budget (batch 32, 20k steps) fit
# our CPUs; 50 DDIM sampling steps (eta 1) instead of 256 keep one plan under a second.
denoiser: {architecture: unet, channels: [32, 128, 256], kernel_size: 5, time_embed_dim: 32}
data: {frame_stride: 5, frame_stack: 1}
schedule: {beta_schedule: cosine, timesteps: 256, sampling_steps: 50, stabilization_step: 0}
train: {steps: 20000, batch_size: 32, lr: 2.0e-4, weight_decay: 0.0, warmup_steps: 0, noise_levels: shared,
        loss_weighting: uniform, ema_decay: 0.995, checkpoint_every: 1000, log_every: 100, threads: 1}
