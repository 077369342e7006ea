# cpu_unet_long_clean_context_70k: the cpu_unet_long_clean_context checkpoint (46000 steps) trained on
# to 70000 steps with the same nearly clean context token, nothing else changed (giant; started
# 2026-12-15, ~2 hours on both cores, resumable over sessions).
# Why: cpu_unet_long_clean_context took giant's valid one-pass samples from 20 to 66 % at DDIM eta 1
# (43 % mid-run at 34000 steps; the jump came as its learning rate decayed;
# figures/00_denoiser/probes/cpu_unet_long_clean_context_giant_step*), 14 points under the
# foundation gate (>= 80 %), with wall crossings (26 % of plans) the main failure left.
# - train.init_from cpu_unet_long_clean_context: its resume state where it is on this machine,
#   otherwise a warm start from its committed float16 weights (a fresh AdamW).
# - steps 70000: the cosine schedule stretched to 70000 steps restarts the learning rate at ~33 %
#   of its peak at step 46000 and decays it to 10 % again.
# Result on giant (figures/00_denoiser/probes/cpu_unet_long_clean_context_70k_giant_step70000*):
# valid at DDIM eta 1 75 % (wall-free 80 %, start warp 7 %, guided valid 79 %), 67 % at eta 0, after
# 124 minutes over two sessions; the best giant model so far, committed as float16 weights. Still 5
# points under the foundation gate (>= 80 %); cpu_unet_long_clean_context_88k trained on
# to 88k steps and did no better (65 % at eta 1).
# Everything else is cpu_unet_long_clean_context's and cpu_unet's (their presets say why).
base: cpu_unet_long_clean_context
train: {steps: 70000, init_from: cpu_unet_long_clean_context}
