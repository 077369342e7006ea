# cpu: the visual maze's canonical perception models (checkpoints/visual_cpu/pointmaze-<maze>/), trained on
# the whole navigate dataset (1000 x 1001 frames). Sections set fields of mctd.visual's dataclasses; the rest
# keep their defaults: vae -> VAEConfig, vae_train -> VAETrainConfig, readouts -> ReadoutConfig;
# data.episodes: the navigate episodes they learn from (none: OGBench's 1000).
# readouts.encoding mean: the planner, the readouts and the performer see z = mu, not the paper's sampled z.
# This VAE's posterior keeps most of the prior's noise in 4 of its 8 dimensions (sigma 0.5-0.9), so sampled
# latents of frames 5 env steps apart differ by 2.2 where their means differ by 0.72; on sampled latents the
# medium position estimator erred 0.30 (mean) and no one-pass plan of 250 was free of warps
# (docs/visual-maze.md, "Latents: sampled or means").
vae: {}
vae_train: {steps: 20000}
readouts: {stride: 5, steps: 20000, encoding: mean}
data: {}
