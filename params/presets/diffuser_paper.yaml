# diffuser_paper: the paper's Diffuser (Appendix, "Diffuser Hyperparameters"): temporal U-Net,
# channels 32/128/256, kernel 5, cosine betas, x0 prediction, lr 2e-4, EMA 0.995, batch 32, 20k steps,
# dense frames. Diffuser's maze2d default of 256 diffusion steps; sampled with DDIM eta 1 over all
# steps (= DDPM ancestral sampling). One noise level per sample; the start is inpainted.
denoiser: {architecture: unet, channels: [32, 128, 256], kernel_size: 5, time_embed_dim: 32}
data: {frame_stride: 1, frame_stack: 1}
schedule: {beta_schedule: cosine, timesteps: 256, sampling_steps: 256, stabilization_step: 0}
train: {steps: 20000, batch_size: 32, lr: 2.0e-4, weight_decay: 0.0, warmup_steps: 0, noise_levels: shared,
        loss_weighting: uniform, ema_decay: 0.995, checkpoint_every: 1000, log_every: 100, threads: 1}
