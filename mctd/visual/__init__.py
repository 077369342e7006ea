"""The visual point maze's learned models (paper Sec. 5.4, appendix "Visual Pointmaze"): a VAE from
64x64 frames to 8-d latents, and the MLPs read off it (position estimator, inverse dynamics)."""
