# cpu_unet_36k: the cpu_unet_long run resumed from 24000 to 36000 steps, nothing else changed (a second
# warm restart). Its large checkpoint is notebook 00's gate checkpoint for large (mctd/eval/gate.py).
base: cpu_unet_long
train: {steps: 36000, init_from: cpu_unet_long}
