# cpu_unet_long_clean_context: stage 3 of the giant U-Net recipe (the `cpu` preset's giant model,
# scripts/train_cpu_models.sh): cpu_unet_long's 24k-step weights trained on to 46000 steps with the
# context token always nearly clean (levels [0, 20)); a warm start (the committed cpu_unet_long has
# weights only). Why, and what it measured: docs/experiment-log.md.
base: cpu_unet_long
train: {steps: 46000, init_from: cpu_unet_long, init_mode: warm_start, context_noise_prob: 1.0, context_max_step: 20, threads: 2}
