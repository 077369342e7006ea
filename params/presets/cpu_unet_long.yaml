# cpu_unet_long: the cpu_unet checkpoint (12000 steps) trained on to 24000 steps, nothing else changed.
# Why: cpu_unet's sample quality was still rising when its cosine schedule ended (medium, unguided
# valid 3 / 10 / 59 % and median start jump 5.6 / 2.7 / 1.5 at 2.5k / 5k / 12k steps;
# figures/00_denoiser/probes/cpu_unet_step*), and every invalid plan fails at the start.
# - train.init_from cpu_unet, steps 24000: continues that run (weights, optimiser, EMA, RNG); the
#   cosine schedule is stretched to 24000 steps, so the learning rate rises from 10 % to ~55 % of its
#   peak at step 12000 and decays again (a warm restart).
# Everything else is cpu_unet's (see params/presets/cpu_unet.yaml for why each value differs from
# the paper's).
denoiser: {architecture: unet, channels: [32, 128, 256], kernel_size: 5, time_embed_dim: 32}
data: {frame_stride: 5, frame_stack: 1}
schedule: {beta_schedule: linear, timesteps: 1000, sampling_steps: 50, stabilization_step: 10,
           partial_denoising_steps: 50}
train: {steps: 24000, batch_size: 32, lr: 2.0e-4, weight_decay: 1.0e-4, warmup_steps: 500,
        lr_decay: cosine, ema_decay: 0.995, pyramid_fraction: 0.5, checkpoint_every: 500, log_every: 100,
        threads: 1, init_from: cpu_unet}
