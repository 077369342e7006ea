# cpu_unet_low_lr_ema: stage 5 of the giant U-Net recipe: the 70k weights trained on at a constant
# low learning rate (2e-5) with a long EMA (0.9995); the last stage (cpu_unet_low_lr_ema_snr100)
# changes only its loss clip. Why, and what it measured: docs/experiment-log.md.
base: cpu_unet_long_clean_context_70k
train: {steps: 82000, init_from: cpu_unet_long_clean_context_70k, init_mode: warm_start,
        lr: 2.0e-5, lr_decay: constant,
        ema_decay: 0.9995, threads: 1}
