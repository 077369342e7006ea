# cpu_unet_long: the cpu_unet checkpoint (12000 steps) trained on to 24000 steps, nothing else changed.
# Why: cpu_unet's sample quality was still rising when its cosine schedule ended (medium, unguided
# valid 3 / 10 / 59 % and median start jump 5.6 / 2.7 / 1.5 at 2.5k / 5k / 12k steps;
# figures/00_denoiser/probes/cpu_unet_step*), and every invalid plan fails at the start.
# - train.init_from cpu_unet, steps 24000: continues that run (weights, optimiser, EMA, RNG); the
#   cosine schedule is stretched to 24000 steps, so the learning rate rises from 10 % to ~55 % of its
#   peak at step 12000 and decays again (a warm restart).
# Everything else is cpu_unet's (params/presets/cpu_unet.yaml says why each value differs from the
# paper's).
base: cpu_unet
train: {steps: 24000, init_from: cpu_unet}
