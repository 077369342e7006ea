# cpu_unet_low_lr_ema_snr100_long: cpu_unet_low_lr_ema_snr100 trained on with its own recipe
# (giant; started 2026-12-16, ~2 hours on one core, beside cpu_unet_low_lr_ema_snr1000).
# Why: snr100's 10454 steps at the constant low learning rate took giant from 75 % (70k) to 78 %
# valid at DDIM eta 1, still rising; this asks whether another ~10k steps of the same close the
# last 2 points to the gate (>= 80 %). It continues snr100's resume state (train_state.pt, optimiser
# and EMA included) where that is beside it; from a fresh clone it warm-starts from the committed
# float16 weights instead.
# Everything else is cpu_unet_low_lr_ema_snr100's.
base: cpu_unet_low_lr_ema_snr100
train: {steps: 92000, init_from: cpu_unet_low_lr_ema_snr100}
