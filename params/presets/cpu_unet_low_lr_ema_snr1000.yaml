# cpu_unet_low_lr_ema_snr1000: cpu_unet_low_lr_ema_snr100_long with the min-SNR clip raised to 1000
# (giant; started 2026-12-16, ~2 hours on one core, beside cpu_unet_low_lr_ema_snr100_long).
# Why: raising the clip from 5 to 100 gave the best giant model (78 % valid at eta 1); the steps it
# still weighs below their SNR are the last ~30 of 1000 (SNR > 100: noise under ~1 world unit), where
# the DDIM sampler's final steps settle the 0.1-0.5-unit wall touches that remain. A clip of 1000
# gives those steps up to 10x more weight and leaves every noisier step's weight as it was.
# Result on giant (figures/00_denoiser/probes/cpu_unet_low_lr_ema_snr1000_giant_step91418_eta1): 10964
# steps in 106 minutes, valid at DDIM eta 1 68 % (wall-free 72 %, guided valid 71 %), 7 points under its
# clip-100 twin: 28 plans touch a wall, 13 of them first in the last 10 frames (5-7 for clip 100), so
# weighting the lowest-noise steps harder frays the plan's end; weights not committed.
# Same start (snr100's step 80454) and steps as cpu_unet_low_lr_ema_snr100_long, so the two differ
# in snr_clip alone.
base: cpu_unet_low_lr_ema_snr100_long
train: {snr_clip: 1000.0}
