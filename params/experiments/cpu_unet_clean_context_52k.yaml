# cpu_unet_clean_context_52k (experiment): cpu_unet_clean_context trained on to 52000 steps, nothing else changed.
# Its history and measured results: docs/experiment-log.md.
base: cpu_unet_clean_context
train: {steps: 52000, init_from: cpu_unet_clean_context}
