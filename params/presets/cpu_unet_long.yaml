# cpu_unet_long: stage 2 of the U-Net recipes: the cpu_unet run resumed from 12000 to 24000 steps,
# nothing else changed (the cosine schedule is stretched, a warm restart of the learning rate).
# Its medium checkpoint is notebook 00's gate checkpoint for medium (mctd/eval/gate.py).
base: cpu_unet
train: {steps: 24000, init_from: cpu_unet}
