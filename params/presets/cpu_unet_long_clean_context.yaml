# cpu_unet_long_clean_context: the committed cpu_unet_long weights (24000 steps) trained on with the
# context token always nearly clean (levels [0, 20)), as cpu_unet_clean_context did from 36000 steps
# (giant; one session of training on both cores).
# Why: on giant, clean-context training was the one lever that moved one-pass samples far (valid at
# DDIM eta 1: 22 -> 46 % in 4000 steps from cpu_unet_36k, 53 % after 12000 more;
# figures/00_denoiser/probes/cpu_unet_clean_context{,_52k}_giant_*), while 12000 steps of the
# release's recipe (24k -> 36k) had moved it 20 -> 22 %. Those runs' resume states were local and are
# gone; this one starts from weights that are committed, so a user can repeat it.
# - train.init_from cpu_unet_long: the committed checkpoint has no resume state, so this is a warm
#   start (its EMA weights as raw and EMA weights, a fresh AdamW; mctd/diffusion/training.py).
# - steps 46000: the cosine schedule stretched to 46000 steps restarts the learning rate at ~52 % of
#   its peak at step 24000 and decays it to 10 %.
# - threads 2: one run on both cores trains 1.8x faster than on one (3.6 vs 2.0 steps/s, giant,
#   measured 2026-12-15), so 22000 steps fit in ~100 minutes.
# - context_noise_prob 1, context_max_step 20: cpu_unet_clean_context's preset says why.
# Result on giant (figures/00_denoiser/probes/cpu_unet_long_clean_context_giant_step*): valid at DDIM
# eta 1 43 % at 34000 steps, 66 % at 46000 (start warp 12 %, wall-free 74 %), 53 % at eta 0; the
# best giant model so far, committed as float16 weights (`python -m mctd convert`), which score as
# the float32 ones. Still 14 points under the foundation gate (>= 80 %).
# Everything else is cpu_unet's (params/presets/cpu_unet.yaml says why each value differs from the
# paper's).
base: cpu_unet_long
train: {steps: 46000, init_from: cpu_unet_long, context_noise_prob: 1.0, context_max_step: 20, threads: 2}
