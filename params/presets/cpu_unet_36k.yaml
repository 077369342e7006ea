# cpu_unet_36k: the cpu_unet_long checkpoint (24000 steps) trained on to 36000 steps, nothing else
# changed. Why: on large, cpu_unet_long's unguided samples were still improving at 24k steps
# (valid at DDIM eta 1: 42 % at 12k, 76 % at 24k; figures/00_denoiser/probes/
# cpu_unet_large_step12000_eta1 and cpu_unet_long_large_step24000_eta1), 4 points under the
# foundation gate (>= 80 %). Result on large: 84 % valid at eta 1, the gate met
# (figures/00_denoiser/probes/cpu_unet_36k_large_step36000_eta1). On giant 22 % (from 20 % at 24k
# steps; figures/00_denoiser/probes/cpu_unet_36k_giant_step36000_eta1): the gate stays far.
# - train.init_from cpu_unet_long, steps 36000: continues that run (weights, optimiser, EMA, RNG);
#   the cosine schedule is stretched to 36000 steps, so the learning rate rises from 10 % to 33 % of
#   its peak at step 24000 and decays again (a second warm restart).
# Everything else is cpu_unet's (params/presets/cpu_unet.yaml says why each value differs from the
# paper's).
base: cpu_unet_long
train: {steps: 36000, init_from: cpu_unet_long}
