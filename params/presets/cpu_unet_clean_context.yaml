# cpu_unet_clean_context: a probe (giant, then large). The cpu_unet_36k checkpoint trained on for 4000 steps
# with the context token always nearly clean (levels [0, 20)) instead of the release's mix (half
# the time [0, 250), half the time any level in [0, 1000)).
# Why: on every maze the plans' first frame lands about 0.16 normalisation std from the start
# (median start jump / std: medium 0.88 / 5.5, large 1.11 / 8.6, giant 2.16 / 13.1 at eta 1;
# figures/00_denoiser/probes), which on giant's wide maze is beyond the 2.0 warp threshold in 56 %
# of plans. The sampler gives the start exactly clean (labelled stabilization_step 10), a level the
# release's training draws for 0.2 % of contexts; here every training context is that close to clean.
# - train.init_from cpu_unet_36k, steps 40000: continues that run (weights, optimiser, EMA, RNG) at
#   the end of its cosine schedule (12 % of the peak learning rate), so 4000 more steps of the old
#   recipe alone would change little (24k -> 36k steps moved giant's valid plans 20 -> 22 %).
# Result on giant (figures/00_denoiser/probes/cpu_unet_clean_context_giant_step*): valid at eta 1
# 22 -> 43 % after 2000 steps, 46 % after 4000 (start warp 56 -> 32 %); at eta 0 16 -> 34 %.
# On large: 84 -> 97 % at eta 1, 72 -> 85 % at eta 0.
# Everything else is cpu_unet's (params/presets/cpu_unet.yaml says why each value differs from the
# paper's).
base: cpu_unet_36k
train: {steps: 40000, init_from: cpu_unet_36k, context_noise_prob: 1.0, context_max_step: 20}
