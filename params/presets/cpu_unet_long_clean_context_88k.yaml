# cpu_unet_long_clean_context_88k: the cpu_unet_long_clean_context_70k checkpoint (70000 steps) trained
# on to 88000 steps with the same nearly clean context token, nothing else changed (giant; ~1.9 hours
# on both cores at 2.7 it/s, resumable over sessions).
# Why: 24000 more clean-context steps (46000 -> 70000, cpu_unet_long_clean_context_70k) took giant's
# valid one-pass samples at DDIM eta 1 from 66 to 75 % (eta 0: 53 -> 67 %; wall-free 74 -> 80 %,
# start warps 12 -> 7 %; figures/00_denoiser/probes/cpu_unet_long_clean_context_70k_giant_step*),
# 5 points under the foundation gate (>= 80 %), and each such leg has paid so far.
# - train.init_from cpu_unet_long_clean_context_70k: its resume state where it is on this machine,
#   otherwise a warm start from its committed float16 weights (a fresh AdamW).
# - steps 88000: the cosine schedule stretched to 88000 steps restarts the learning rate at ~19 %
#   of its peak at step 70000 and decays it to 10 % again. 18000 steps, not 24000 as the last leg:
#   the machine of 2026-12-16 trains at 2.7 it/s (3.4 before), and the leg has to finish, decay
#   included, inside one session.
# Result on giant (figures/00_denoiser/probes/cpu_unet_long_clean_context_88k_giant_step88000*):
# valid at DDIM eta 1 65 % (wall-free 73 %, start warp 8 %, guided valid 84 %), 66 % at eta 0, after
# 120 minutes in one session: no better than the 70k weights (75 / 67 %), weights not committed.
# Everything else is cpu_unet_long_clean_context's and cpu_unet's (their presets say why).
base: cpu_unet_long_clean_context
train: {steps: 88000, init_from: cpu_unet_long_clean_context_70k}
