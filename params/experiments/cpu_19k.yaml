# cpu_19k (experiment): control for cpu_clean_context: the giant `cpu` transformer trained on to 19000 steps with the release's context noise.
# Its history and measured results: docs/experiment-log.md.
base: cpu
train: {steps: 19000, init_from: cpu}
