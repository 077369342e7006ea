# cpu: the committed cube performers (checkpoints/performer_cpu/): 2 critics and 16 candidates
# (mctd.performer.dql.DQLConfig's defaults), 60k steps on the cpu-sized play data.
dql: {}
train: {steps: 60000}
data: {size: cpu}
