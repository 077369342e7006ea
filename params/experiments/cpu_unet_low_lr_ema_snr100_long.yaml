# cpu_unet_low_lr_ema_snr100_long (experiment): cpu_unet_low_lr_ema_snr100 trained on to 92000 steps with its own recipe.
# Its history and measured results: docs/experiment-log.md.
base: cpu_unet_low_lr_ema_snr100
train: {steps: 92000, init_from: cpu_unet_low_lr_ema_snr100}
