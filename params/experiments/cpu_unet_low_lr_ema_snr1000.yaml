# cpu_unet_low_lr_ema_snr1000 (experiment): cpu_unet_low_lr_ema_snr100_long with the min-SNR loss clip raised to 1000.
# Its history and measured results: docs/experiment-log.md.
base: cpu_unet_low_lr_ema_snr100_long
train: {snr_clip: 1000.0}
