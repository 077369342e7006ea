# cpu_unet_long_clean_context_70k: stage 4 of the giant U-Net recipe: cpu_unet_long_clean_context
# resumed to 70000 steps, nothing else changed. Why, and what it measured: docs/experiment-log.md.
base: cpu_unet_long_clean_context
train: {steps: 70000, init_from: cpu_unet_long_clean_context, init_mode: resume}
