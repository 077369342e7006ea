"""Probe: why does MCTD find no goal-reaching plan on a task (Table 1, our configuration)? Re-runs one
episode with the tree kept and prints the start-goal path length through the maze (BFS over cells,
for measurement only), then over every simulated plan: how close it gets to the goal, its length,
the share that warp (and at which step size), the share crossing walls.
Usage: python experiments/table1_levers/no_goal_probe.py MAZE TASK_ID SEED [KEY=VALUE ...]"""
from collections import deque

import numpy as np
from probe_args import probe_episode

task, ep = probe_episode()
first = ep["plans"][0]
start, goal, g = np.asarray(first["start"])[:2], np.asarray(ep["goal"])[:2], task.geometry
s_ij, g_ij = tuple(g.xy_to_ij(start)), tuple(g.xy_to_ij(goal))
dist, queue = {s_ij: 0}, deque([s_ij])
while queue:
    c = queue.popleft()
    for d in ((0, 1), (1, 0), (0, -1), (-1, 0)):
        n = (c[0] + d[0], c[1] + d[1])
        if g.maze_map[n] == 0 and n not in dist:
            dist[n] = dist[c] + 1
            queue.append(n)
print(f"start {s_ij} goal {g_ij}: {dist.get(g_ij)} cells = {4 * dist.get(g_ij, 0)} units through the maze, "
      f"{np.linalg.norm(goal - start):.1f} straight; horizon {task.horizon} steps; success {ep['success']}, "
      f"{ep['searches']} searches")
nodes, stack = [], [first["tree"]]
while stack:
    n = stack.pop()
    stack.extend(n.children.values())
    if n.simulated is not None:
        nodes.append(n)
closest, lengths, warped, walls, top = [], [], 0, 0, []
for n in nodes:
    pts = np.concatenate([start[None], np.asarray(n.simulated)[:, :2]])
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=-1)
    closest.append(np.linalg.norm(pts - goal, axis=-1).min())
    lengths.append(steps.sum())
    top.append(steps.max())
    warped += bool((steps > task.warp_threshold).any())
    walls += g.path_crosses_wall(pts)
q = lambda v: np.round(np.percentile(v, [0, 25, 50, 75, 100]), 1).tolist()
print(f"{len(nodes)} simulated plans: closest approach to goal (min/25/50/75/max) {q(closest)}; "
      f"path length {q(lengths)}; top step {q(top)}; warp {warped / len(nodes):.0%}; cross walls {walls / len(nodes):.0%}")
