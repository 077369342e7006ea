# cpu_unet_long_clean_context_94k: the cpu_unet_long_clean_context_70k checkpoint (70000 steps) trained
# on to 94000 steps with the same nearly clean context token, nothing else changed (giant; started
# 2026-12-15, ~2 hours on both cores, resumable over sessions).
# Why: 24000 more clean-context steps (46000 -> 70000, cpu_unet_long_clean_context_70k) took giant's
# valid one-pass samples at DDIM eta 1 from 66 to 75 % (eta 0: 53 -> 67 %; wall-free 74 -> 80 %,
# start warps 12 -> 7 %; figures/00_denoiser/probes/cpu_unet_long_clean_context_70k_giant_step*),
# 5 points under the foundation gate (>= 80 %), and each such leg has paid so far.
# - train.init_from cpu_unet_long_clean_context_70k: its resume state where it is on this machine,
#   otherwise a warm start from its committed float16 weights (a fresh AdamW).
# - steps 94000: the cosine schedule stretched to 94000 steps restarts the learning rate at ~24 %
#   of its peak at step 70000 and decays it to 10 % again.
# Everything else is cpu_unet_long_clean_context's and cpu_unet's (their presets say why).
base: cpu_unet_long_clean_context
train: {steps: 94000, init_from: cpu_unet_long_clean_context_70k}
