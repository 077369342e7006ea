"""Maze geometry shared by point-maze planning, evaluation and plotting (OGBench layouts).

OGBench's maze: a grid `maze_map` (1 = wall) of square cells of side `unit` = 4; cell (i, j) has its
centre at (x, y) = (unit * j - 4, unit * i - 4). Kept free of the simulator so plans can be checked
and drawn without building an environment.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MazeGeometry:
    maze_map: np.ndarray    # (rows, cols) int, 1 = wall
    unit: float = 4.0       # cell side in world units
    offset: float = 4.0     # world coordinate of cell (0, 0)'s centre is (-offset, -offset)

    def ij_to_xy(self, ij) -> np.ndarray:
        i, j = ij
        return np.array([j * self.unit - self.offset, i * self.unit - self.offset], dtype=np.float64)

    def xy_to_ij(self, xy: np.ndarray) -> np.ndarray:
        """Cell indices of world points (..., 2) -> (..., 2) int (row i, column j)."""
        xy = np.asarray(xy, dtype=np.float64)
        j = np.floor((xy[..., 0] + self.offset + 0.5 * self.unit) / self.unit).astype(int)
        i = np.floor((xy[..., 1] + self.offset + 0.5 * self.unit) / self.unit).astype(int)
        return np.stack([i, j], axis=-1)

    def in_wall(self, xy: np.ndarray) -> np.ndarray:
        """True where a world point lies inside a wall block or outside the map."""
        ij = self.xy_to_ij(xy)
        rows, cols = self.maze_map.shape
        inside = (ij[..., 0] >= 0) & (ij[..., 0] < rows) & (ij[..., 1] >= 0) & (ij[..., 1] < cols)
        wall = np.ones(ij.shape[:-1], dtype=bool)
        wall[inside] = self.maze_map[ij[..., 0][inside], ij[..., 1][inside]] == 1
        return wall

    def along(self, points: np.ndarray, resolution: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
        """Points on the polyline through `points` (T, 2), at most `resolution` units apart, and the
        segment each lies on (segment k ends at points[k + 1]; the first point counts as segment 0)."""
        points = np.asarray(points, dtype=np.float64)
        seg = np.diff(points, axis=0)
        n = max(1, int(np.ceil(np.linalg.norm(seg, axis=-1).max(initial=0.0) / resolution)))
        fractions = np.arange(1, n + 1) / n                      # each segment's end point included
        dense = (points[:-1, None, :] + fractions[None, :, None] * seg[:, None, :]).reshape(-1, 2)
        return np.concatenate([points[:1], dense]), np.concatenate([[0], np.repeat(np.arange(len(seg)), n)])

    def path_crosses_wall(self, points: np.ndarray, resolution: float = 0.25) -> bool:
        """True if the polyline through `points` (T, 2) touches a wall, checked every `resolution` units."""
        return bool(self.in_wall(self.along(points, resolution)[0]).any())

    def wall_depth(self, xy: np.ndarray) -> np.ndarray:
        """How deep world points (N, 2) lie inside walls: the distance to the nearest free cell
        (0 in free space)."""
        centres = np.array([self.ij_to_xy(c) for c in self.free_cells()])
        gap = np.maximum(np.abs(np.asarray(xy, dtype=np.float64)[:, None] - centres[None]) - self.unit / 2, 0.0)
        return np.linalg.norm(gap, axis=-1).min(axis=1)

    def wall_touch(self, points: np.ndarray, resolution: float = 0.25) -> dict | None:
        """Where the polyline through `points` (T, 2) first enters a wall and how deep it goes: None
        if it never does, else {"segment": first segment touching (k: into points[k + 1]), "depth":
        largest depth in world units, "cell": [i, j] of the deepest point}."""
        dense, segment = self.along(points, resolution)
        inside = self.in_wall(dense)
        if not inside.any():
            return None
        depth = self.wall_depth(dense[inside])
        deepest = int(np.argmax(depth))
        return dict(segment=int(segment[inside][0]), depth=float(depth[deepest]),
                    cell=[int(v) for v in self.xy_to_ij(dense[inside][deepest])])

    def free_cells(self) -> list[tuple[int, int]]:
        return [tuple(map(int, ij)) for ij in np.argwhere(self.maze_map == 0)]

    def vertex_cells(self) -> list[tuple[int, int]]:
        """Free cells that are not straight corridor pieces (OGBench's goal cells for `navigate`)."""
        m = self.maze_map
        out = []
        for i, j in self.free_cells():
            vertical = m[i - 1, j] == 0 and m[i + 1, j] == 0 and m[i, j - 1] == 1 and m[i, j + 1] == 1
            horizontal = m[i, j - 1] == 0 and m[i, j + 1] == 0 and m[i - 1, j] == 1 and m[i + 1, j] == 1
            if not (vertical or horizontal):
                out.append((i, j))
        return out

    def cell_distances(self, source) -> np.ndarray:
        """BFS distance in cells from `source` (i, j) to every cell (-1 for walls / unreachable)."""
        dist = -np.ones(self.maze_map.shape, dtype=int)
        dist[source] = 0
        queue = deque([tuple(source)])
        while queue:
            i, j = queue.popleft()
            for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                ni, nj = i + di, j + dj
                if self.maze_map[ni, nj] == 0 and dist[ni, nj] < 0:
                    dist[ni, nj] = dist[i, j] + 1
                    queue.append((ni, nj))
        return dist

    def shortest_path(self, start_xy, goal_xy, spacing: float) -> np.ndarray:
        """Points at most `spacing` apart from `start_xy` to `goal_xy` through the centres of the cells
        of a shortest 4-connected cell path (the BFS oracle's corridor; ties: up, down, left, right),
        both ends and every turn included: (N, 2)."""
        if spacing <= 0:
            raise ValueError(f"spacing must be > 0, got {spacing}")
        start_xy, goal_xy = np.asarray(start_xy, dtype=np.float64)[:2], np.asarray(goal_xy, dtype=np.float64)[:2]
        goal_ij = tuple(int(v) for v in self.xy_to_ij(goal_xy))
        dist = self.cell_distances(goal_ij)
        cell = tuple(int(v) for v in self.xy_to_ij(start_xy))
        if dist[cell] < 0:
            raise ValueError(f"no free path from {start_xy} to {goal_xy}")
        waypoints = [start_xy]
        while dist[cell] > 0:
            i, j = cell
            cell = next((i + di, j + dj) for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1))
                        if dist[i + di, j + dj] == dist[cell] - 1)
            waypoints.append(self.ij_to_xy(cell) if dist[cell] > 0 else goal_xy)
        waypoints = np.array(waypoints if len(waypoints) > 1 else [start_xy, goal_xy])
        length = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=-1))])
        at = np.union1d(np.arange(0.0, length[-1], spacing), length)   # the corners kept: never cut
        return np.stack([np.interp(at, length, waypoints[:, k]) for k in range(2)], axis=-1)
