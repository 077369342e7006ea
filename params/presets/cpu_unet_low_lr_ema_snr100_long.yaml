# cpu_unet_low_lr_ema_snr100_long: cpu_unet_low_lr_ema_snr100 trained on with its own recipe
# (giant; started 2026-12-16, ~2 hours on one core, beside cpu_unet_low_lr_ema_snr1000).
# Why: snr100's 10454 steps at the constant low learning rate took giant from 75 % (70k) to 78 %
# valid at DDIM eta 1, still rising; this asks whether another ~10k steps of the same close the
# last 2 points to the gate (>= 80 %). It continues snr100's resume state (train_state.pt, optimiser
# and EMA included) where that is beside it; from a fresh clone it warm-starts from the committed
# float16 weights instead.
# Result on giant (figures/00_denoiser/probes/cpu_unet_low_lr_ema_snr100_long_giant_step91383_eta1): 10929
# steps in 106 minutes (to step 91383), valid at DDIM eta 1 75 % (wall-free 78 %, start warp 4 %, guided
# valid 87 %): fewer start warps but more wall touches (22, from 16; 7 in the last 10 frames), so more of
# the same recipe does not pay; weights not committed.
# Everything else is cpu_unet_low_lr_ema_snr100's.
base: cpu_unet_low_lr_ema_snr100
train: {steps: 92000, init_from: cpu_unet_low_lr_ema_snr100}
