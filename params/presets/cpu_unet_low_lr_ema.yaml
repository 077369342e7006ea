# cpu_unet_low_lr_ema: the giant cpu_unet_long_clean_context_70k weights trained on at its final,
# constant learning rate with a long weight average (giant; started 2026-12-16, ~2 hours on one core).
# Why: where giant's plans still break they break shallowly: 15 of the 20 wall-touching plans of the
# 70k checkpoint (eta 1, seed 0) enter a wall by under 0.5 units (an eighth of a cell), at the first
# corner after task 4's start or in the last frames (figures/00_denoiser/probes/README.md, "Where giant
# plans touch walls"). Training on with the learning rate restarted (cpu_unet_long_clean_context_88k)
# did worse (65 % valid at eta 1, 75 % for 70k).
# This run keeps the 70k solution and averages out the optimiser's noise instead:
# - lr 2.0e-5, lr_decay constant: the cosine schedule's last value (10 % of the 2e-4 peak), no restart.
# - ema_decay 0.9995: weights averaged over ~2000 steps instead of ~200 (0.995).
# - threads 1: it trains beside cpu_unet_low_lr_ema_snr100, one core each.
# Result on giant (figures/00_denoiser/probes/cpu_unet_low_lr_ema_giant_step80350_eta1): 10350 steps in
# 118 minutes, valid at DDIM eta 1 76 % (wall-free 85 %, start warp 10 %, guided valid 85 %), within the
# error of 100 samples of 70k's 75 %; weights not committed (cpu_unet_low_lr_ema_snr100 did better).
# Everything else is cpu_unet_long_clean_context_70k's.
base: cpu_unet_long_clean_context_70k
train: {steps: 82000, init_from: cpu_unet_long_clean_context_70k, lr: 2.0e-5, lr_decay: constant,
        ema_decay: 0.9995, threads: 1}
