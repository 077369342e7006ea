# cpu_unet_long_clean_context_88k (experiment): cpu_unet_long_clean_context_70k trained on to 88000 steps (a restarted learning rate), nothing else changed.
# Its history and measured results: docs/experiment-log.md.
base: cpu_unet_long_clean_context
train: {steps: 88000, init_from: cpu_unet_long_clean_context_70k}
