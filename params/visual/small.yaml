# small: small mode's perception models (tests, CI): the same code on 20 navigate episodes, a narrow VAE
# trained 60 steps and readouts fitted 200 steps on its latent means, as cpu's. Its latents do not show the ball.
vae: {channels: [4, 8, 16, 32]}
vae_train: {steps: 60, batch_size: 16, checkpoint_every: 30, log_every: 10, kl_warmup_steps: 20}
readouts: {stride: 5, steps: 200, samples: 5000, encoding: mean}   # the cpu recipe's latents
data: {episodes: 20}
