# cpu: the canonical planning model of every notebook, sized to train on our 2-core CPU in a few hours
# per maze. On most tasks it is this Diffusion-Forcing transformer; `tasks:` names the preset whose
# checkpoint plans instead where MCTD measured better with it (README "Models",
# experiments/canonical_model/). Differences from `paper` and why:
# - frame_stride 5 (Fast-MCTD's sparse plans): 5x fewer tokens per plan; dense tokens did not join up
#   in short CPU runs.
# - 4 layers instead of 12 (~3x faster steps); batch 256 instead of 1024.
# - warm-up 1k, cosine decay and EMA 0.999: short runs need the lower final learning rate and averaging.
denoiser: {d_model: 128, layers: 4, heads: 4, feedforward: 512, level_embed_dim: 64}
data: {frame_stride: 5, frame_stack: 10}
schedule: {beta_schedule: linear, timesteps: 1000, sampling_steps: 50, stabilization_step: 10}
train: {steps: 15000, batch_size: 256, lr: 5.0e-4, weight_decay: 1.0e-4, warmup_steps: 1000,
        lr_decay: cosine, ema_decay: 0.999, checkpoint_every: 500, log_every: 100, threads: 1}
# On large and giant the canonical model is a Diffusion-Forcing U-Net: the rule of
# docs/planning-speed.md (within seed noise of the best MCTD success at Table 1's configuration, then
# the lowest median planning time; experiments/planning_speed/table.md) picks cpu_unet_36k on large
# and cpu_unet_low_lr_ema_snr100 on giant. This transformer's recipe for them is still
# `train --preset cpu --task pointmaze-large` (or -giant).
# On both visual mazes it is cpu_unet (Table 3's MCTD: this transformer's latent plans leap between
# its 10-frame tokens, the U-Net's one frame a token do not: docs/visual-maze.md "Planning").
tasks: {pointmaze-large: cpu_unet_36k, visual-pointmaze-medium: cpu_unet, visual-pointmaze-large: cpu_unet, pointmaze-giant: cpu_unet_low_lr_ema_snr100, cube-single: cube_cpu, cube-double: cube_cpu, cube-triple: cube_cpu, cube-quadruple: cube_cpu}
