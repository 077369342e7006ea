# cpu_unet_clean_context (experiment): cpu_unet_36k trained on for 4000 steps with the context token always nearly clean (levels [0, 20)).
# Its history and measured results: docs/experiment-log.md.
base: cpu_unet_36k
train: {steps: 40000, init_from: cpu_unet_36k, context_noise_prob: 1.0, context_max_step: 20}
