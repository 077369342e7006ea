# cpu_unet_long_clean_context (experiment): stage 3 of the giant U-Net recipe: cpu_unet_long trained on to 46000 steps with the context token always nearly clean (levels [0, 20)); a warm start (the committed cpu_unet_long has weights only).
# Its history and measured results: docs/experiment-log.md.
base: cpu_unet_long
train: {steps: 46000, init_from: cpu_unet_long, init_mode: warm_start, context_noise_prob: 1.0, context_max_step: 20, threads: 2}
