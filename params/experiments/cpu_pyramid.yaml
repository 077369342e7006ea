# cpu_pyramid (experiment): the `cpu` transformer trained 3000 steps more on pyramid rows (pyramid_fraction 0.5) and sampled at pyramid slope 5.
# Its history and measured results: docs/experiment-log.md.
base: cpu
schedule: {pyramid_slope: 5}
train: {steps: 18000, pyramid_fraction: 0.5, init_from: cpu}
