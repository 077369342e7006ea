# cpu_unet_clean_context_80k: the cpu_unet_clean_context_52k checkpoint trained on to 80000 steps with
# the same nearly clean context token, nothing else changed (giant; a run spread over sessions).
# Why: the 12k clean-context steps of cpu_unet_clean_context_52k moved giant's valid one-pass samples
# 46 -> 53 % at DDIM eta 1 and they were still rising (~6 points per 10k steps;
# figures/00_denoiser/probes/cpu_unet_clean_context_52k_giant_step52000_eta1), 27 points under the
# foundation gate (>= 80 %).
# - train.init_from cpu_unet_clean_context_52k, steps 80000: continues that run (weights, optimiser,
#   EMA, RNG); the cosine schedule stretched to 80000 steps restarts the learning rate at ~35 % of
#   its peak at step 52000 and decays it to 10 % (a warm restart). ~4 CPU-hours on one core;
#   resumable (`--minutes`).
# Everything else is cpu_unet_clean_context's and cpu_unet's (their presets say why).
base: cpu_unet_clean_context_52k
train: {steps: 80000, init_from: cpu_unet_clean_context_52k}
