# small: small mode's performer (tests, CI): a 32-wide net trained 40 steps on 3 cpu-sized episodes.
dql: {hidden: 32, candidates: 4}
train: {steps: 40, batch_size: 32, checkpoint_every: 20, log_every: 10}
data: {size: cpu, episodes: 3}
