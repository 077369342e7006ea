# cpu_unet: Diffusion Forcing on Diffuser's temporal U-Net (per-token noise levels); stage 1 of every
# U-Net recipe (scripts/train_cpu_models.sh). Differences from `cpu` and why:
# - architecture unet, channels 32/128/256, kernel 5 (Diffuser's network, paper appendix): convolutions
#   over neighbouring frames join frames smoothly. train.noise_levels per_token makes it read one level
#   per frame (Sec. 3.2's per-token levels; `denoiser.noise_levels` is derived).
# - frame_stack 1: a token is one planned frame, so the pyramid runs over 100 frames (5 env steps each).
# - batch 32, lr 2e-4, EMA 0.995 (Diffuser's training settings, which fit our CPU), a 500-step warm-up
#   and cosine decay as in `cpu`; pyramid_fraction 0.5: half the samples train on pyramid rows.
# - schedule.partial_denoising_steps 50 (MCTD's rows per expansion): 100 frame tokens make 150 pyramid
#   rows, so the paper's 20 rows would build an 8-deep tree that 500 searches never finish; 50 rows
#   give depth 3, the `cpu` tree's depth.
# The noise schedule, stabilisation step and loss weighting stay the transformer's (min-SNR).
denoiser: {architecture: unet, channels: [32, 128, 256], kernel_size: 5, time_embed_dim: 32}
data: {frame_stride: 5, frame_stack: 1}
schedule: {beta_schedule: linear, timesteps: 1000, sampling_steps: 50, stabilization_step: 10,
           partial_denoising_steps: 50}
train: {steps: 12000, batch_size: 32, lr: 2.0e-4, weight_decay: 1.0e-4, warmup_steps: 500,
        lr_decay: cosine, ema_decay: 0.995, pyramid_fraction: 0.5, checkpoint_every: 500, log_every: 100,
        threads: 1}
