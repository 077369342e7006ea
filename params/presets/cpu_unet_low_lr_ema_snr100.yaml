# cpu_unet_low_lr_ema_snr100: cpu_unet_low_lr_ema with the min-SNR loss weight clipped at 100
# instead of 5 (giant; started 2026-12-16, ~2 hours on one core, beside cpu_unet_low_lr_ema).
# Why: giant's remaining wall touches are 0.1-0.5 units deep (cpu_unet_low_lr_ema says where), a
# detail the last DDIM steps settle: at diffusion steps 19 and 39 the noise is ~1.0 and ~1.8 world
# units (SNR 172 and 51). min(SNR, 5) (release) weighs every step below ~130 alike, so those steps'
# small errors hardly move the weights. snr_clip 100 gives them 20x and 10x their weight and leaves
# the noisier steps' (SNR < 5) unchanged.
# Result on giant (figures/00_denoiser/probes/cpu_unet_low_lr_ema_snr100_giant_step80454_eta1): 10454
# steps in 118 minutes, valid at DDIM eta 1 78 % (wall-free 84 %, start warp 9 %, guided valid 83 %; task
# 4 65 % from 70k's 50 %): the best giant model, committed as float16 weights and giant's gate
# checkpoint (mctd/eval/gate.py), 2 points under the gate (>= 80 %) at that single seed; pooled over
# the gate's sampling seeds 0-9 (1000 plans, figures/00_denoiser/gate.md) 80.1 %: met, at the edge.
# Everything else is cpu_unet_low_lr_ema's, so the two differ in snr_clip alone.
base: cpu_unet_low_lr_ema
train: {snr_clip: 100.0}
