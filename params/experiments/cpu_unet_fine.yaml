# cpu_unet_fine (experiment): cpu_unet with the U-Net's finest skip connection read back (a probe of the start warp).
# Its history and measured results: docs/experiment-log.md.
base: cpu_unet
denoiser: {full_resolution_skip: true}
