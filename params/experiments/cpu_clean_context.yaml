# cpu_clean_context (experiment): the giant `cpu` transformer trained on to 19000 steps with the context token always nearly clean (levels [0, 20)).
# Its history and measured results: docs/experiment-log.md.
base: cpu
train: {steps: 19000, init_from: cpu, context_noise_prob: 1.0, context_max_step: 20}
