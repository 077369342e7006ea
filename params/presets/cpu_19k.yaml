# cpu_19k: the control for cpu_clean_context. The giant `cpu` transformer (stopped at 12800 of 15000
# steps) trained on to 19000 steps with the release's context noise, nothing else changed, so the
# two differ only in the context token's training levels.
# - train.init_from cpu, steps 19000: continues that run (weights, optimiser, EMA, RNG) on the same
#   stretched cosine schedule as cpu_clean_context (~33 % of the peak learning rate at step 12800).
# Result on giant (figures/04_scaling/clean_context_control): Fast-MCTD 75 % at 0.80 s against
# cpu_clean_context's 86 % at 0.63 s in the same run (cpu: 63 %, 1.12 s in an earlier one).
# Everything else is cpu's (params/presets/cpu.yaml says why each value differs from the paper's).
base: cpu
train: {steps: 19000, init_from: cpu}
