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
# Everything else is cpu's (params/presets/cpu.yaml says why each value differs from the paper's).
base: cpu
train: {steps: 19000, init_from: cpu, context_noise_prob: 1.0, context_max_step: 20}
