# cube_small: small mode's cube planner: the small preset's tiny transformer on 3 play episodes
# (seconds to generate and train; its plans are not good). The small preset plans cube tasks with it.
base: small
data: {size: cpu, episodes: 3}
