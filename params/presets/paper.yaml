# paper: the paper's Diffusion-Forcing / MCTD hyperparameters (Appendix, "Diffusion Forcing
# Hyperparameters") with the release's details. Meant for a GPU: on our 2-core CPU it takes weeks.
# (16-mixed precision training is a GPU option and is not applied on CPU.)
denoiser: {d_model: 128, layers: 12, heads: 4, feedforward: 512, level_embed_dim: 64}
data: {frame_stride: 1, frame_stack: 10}
schedule: {beta_schedule: linear, timesteps: 1000, sampling_steps: 50, stabilization_step: 10}
train: {steps: 200005, batch_size: 1024, lr: 5.0e-4, weight_decay: 1.0e-4, warmup_steps: 10000,
        lr_decay: constant, ema_decay: 0.0, checkpoint_every: 5000, log_every: 100}
