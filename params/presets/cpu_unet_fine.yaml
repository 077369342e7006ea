# cpu_unet_fine: cpu_unet with the U-Net's finest skip connection read back (a probe of the start warp).
# Why: every invalid cpu_unet plan fails at the start (its first planned frame lands a median 1.5
# units from the start on medium, 4.7 on giant; README "Where plans break"), never between frames.
# Diffuser's layout (kept by cpu_unet) never reads the full-resolution skip: each frame's output is
# rebuilt from half-resolution features, so the first frame sees the clean start frame only after a
# stride-2 round trip. denoiser.full_resolution_skip adds one residual block at full resolution that
# reads it. Everything else is cpu_unet's, so the two differ in that block alone.
base: cpu_unet
denoiser: {full_resolution_skip: true}
