# cpu_pyramid: the cpu checkpoint (15000 steps) trained 3000 steps more on the levels its planners
# query, and sampled with the steeper pyramid. Differences from `cpu` and why (measured on medium,
# figures/00_denoiser/probes, README "Where plans break"):
# - schedule.pyramid_slope 5: each token is 5 sampling steps behind the previous one, the release's
#   level gradient per env step on tokens 5x longer (frame stride 5); ~100 rows as in the release,
#   so MCTD's tree is 5 expansions deep. Unguided valid plans 35 -> 57 % with no retraining.
# - train.pyramid_fraction 0.5: half the samples take their token levels from one random row of
#   that pyramid (the rest: the release's independent levels). 62 % (release levels, same extra
#   steps) -> 70 % valid.
# - train.init_from cpu, steps 18000: continues the cpu run (weights, optimiser, EMA, RNG); the
#   cosine schedule is stretched to 18000 steps.
# Planning with MCTD it is no better than `cpu` sampled at slope 5 (medium 68 vs 76 %, large 68 vs
# 64 %; README, Table 1): the better unguided samples did not carry over to solved episodes.
# Everything else is cpu's (params/presets/cpu.yaml says why each value differs from the paper's).
base: cpu
schedule: {pyramid_slope: 5}
train: {steps: 18000, pyramid_fraction: 0.5, init_from: cpu}
