# cpu: the visual maze's canonical perception models (checkpoints/visual_cpu/pointmaze-<maze>/), trained on
# the whole navigate dataset (1000 x 1001 frames). Sections set fields of mctd.visual's dataclasses; the rest
# keep their defaults: vae -> VAEConfig, vae_train -> VAETrainConfig, readouts -> ReadoutConfig;
# data.episodes: the navigate episodes they learn from (none: OGBench's 1000).
vae: {}
vae_train: {steps: 20000}
readouts: {stride: 5, steps: 20000}
data: {}
