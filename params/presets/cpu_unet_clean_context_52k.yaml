# cpu_unet_clean_context_52k: the cpu_unet_clean_context checkpoint (40000 steps) trained on to
# 52000 steps with the same nearly clean context token, nothing else changed (giant).
# Why: 4000 steps of clean-context training at the end of cpu_unet_36k's cosine schedule doubled
# giant's valid one-pass samples (22 -> 46 % at DDIM eta 1), and they were still rising (43 % after
# 2000 steps), but the learning rate was at its 10 % floor. The cosine schedule stretched to 52000
# steps restarts it at ~21 % of the peak at step 40000 and decays it to 10 % again (a warm restart),
# so these 12000 steps can move the weights further than the 4000 did.
# - train.init_from cpu_unet_clean_context: continues that run (weights, optimiser, EMA, RNG).
# Everything else is cpu_unet_clean_context's (its preset says why the context is nearly clean) and
# cpu_unet's (params/presets/cpu_unet.yaml says why each value differs from the paper's).
base: cpu_unet_clean_context
train: {steps: 52000, init_from: cpu_unet_clean_context}
