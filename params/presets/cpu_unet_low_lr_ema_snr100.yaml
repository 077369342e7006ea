# cpu_unet_low_lr_ema_snr100: the last stage of the giant U-Net recipe (scripts/train_cpu_models.sh):
# cpu_unet_low_lr_ema with the min-SNR loss weight clipped at 100 instead of 5, stopped at step 80454
# as the committed run was (`stop_at`; the constant learning rate makes `steps` matter only there).
# Its giant checkpoint is the `cpu` preset's giant model and notebook 00's gate checkpoint for giant.
# Why the clip: the last DDIM steps (SNR ~50-170) settle how close a plan passes a wall; min(SNR, 5)
# weighs every step below SNR ~130 alike, so those steps' small errors hardly move the weights. A clip
# of 100 gives them 10-20x their weight and leaves the noisier steps' (SNR < 5) unchanged.
base: cpu_unet_low_lr_ema
train: {snr_clip: 100.0, stop_at: {pointmaze-giant: 80454}}
