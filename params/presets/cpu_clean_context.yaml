# cpu_clean_context: the giant `cpu` transformer (Table 1's planning model; its run stopped at 12800
# of 15000 steps) trained on to 19000 steps with the context token always nearly clean (levels
# [0, 20)), as cpu_unet_clean_context does for the U-Net.
# Why: the giant transformer's one-pass samples are never valid (README, sample quality: 68 % warp
# at the start, 100 % at a token boundary), and Fast-MCTD on giant spends its time in rounds that
# simulate no goal-reaching plan; a nearly clean context doubled the giant U-Net's valid share in
# 4000 steps. A separate preset so that Table 1's stored `cpu` episodes stay valid.
# - train.init_from cpu, steps 19000: continues that run (weights, optimiser, EMA, RNG); the cosine
#   schedule stretched to 19000 steps puts the learning rate at ~33 % of its peak at step 12800,
#   decaying to 10 % (a warm restart).
# Result on giant (100 episodes, 5 tasks x 20 seeds, Fast-MCTD + stop on simulation, eta 1, gradient
# every 10, 15 selections per round; figures/04_scaling/clean_context_{giant,control}): 86 % success
# at a median 0.63 s, against 63 % / 1.12 s with `cpu` and 75 % / 0.80 s with cpu_19k (the same 6.2k
# steps with the release's context); one Diffuser plan 0.92-1.00 s. One-pass samples stay invalid
# (1-2 % valid; 95-98 % warp at a token boundary; figures/00_denoiser/probes/cpu_clean_context_giant_*).
# Everything else is cpu's (params/presets/cpu.yaml says why each value differs from the paper's).
base: cpu
train: {steps: 19000, init_from: cpu, context_noise_prob: 1.0, context_max_step: 20}
