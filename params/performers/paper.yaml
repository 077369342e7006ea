# paper: the authors' cube performer (goal-conditioned Diffusion-QL; ../../docs and
# mctd/performer/dql.py): a 64-critic ensemble, 50 candidate actions, 200k steps on OGBench's play data.
dql: {critics: 64, candidates: 50}
train: {}
data: {size: paper}
