"""Frames of the visual point maze (paper Sec. 5.4), fast and faithful.

OGBench's point maze seen by its top-down camera as 64x64 RGB frames (`ob_type='pixels'`).
MuJoCo renders 12-20 such frames per CPU-second here, hours per dataset. The camera and the maze
are fixed and only a few pixels around the ball change, so `BallCompositor` renders the maze once
without the ball and composites the ball in: per pixel,

    frame = C + T x background,

C the ball's own light (premultiplied by its coverage), T what it lets through (1 - coverage, times
its shadow). C and T are rendered once per sub-pixel phase (1 / `phases` of a
pixel in x and y) at anchors `anchor_spacing` world units apart, with the walls removed, over a
white and then a black floor (two renders solve for C and T). A frame takes the sprite of the
nearest anchor at the ball's phase, shifted by whole pixels (anchors 2 units apart: at most ~3
pixels; the ball's parallax, its top nearer the camera than its centre, then changes at most one of
MuJoCo's 4 multisamples of a pixel, measured in tests/test_visual_frames.py). Walls are taller than the ball, so a pixel
whose background is a wall's top keeps it; a wall's visible side faces the camera, so a ball beside
it (it cannot be inside) is in front of it. Horizontal planes project affinely under a camera
looking straight down, so the ball's pixel position is exact.

`MujocoFrames` renders with MuJoCo itself (the `renderer="mujoco"` option, and the reference the
compositor is tested against).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mctd.errors import choice
from mctd.io import atomic_path, cache_dir, commit

RENDERERS = ("composite", "mujoco")
SPRITES = Path(__file__).resolve().parents[2] / "checkpoints" / "sprites"  # committed, one file per maze
FRAME_SIZE = 64     # OGBench's pixel observations: 64 x 64 x 3
FAR = (1000.0, 1000.0)  # a ball position outside the view: the background


def pixel_env(maze: str):
    """OGBench's point maze with pixel observations (its camera, colours and lights)."""
    from mctd.tasks.pointmaze import make_ogbench_env

    env = make_ogbench_env(maze, noise=False, max_episode_steps=10, terminate_at_goal=False, ob_type="pixels",
                           width=FRAME_SIZE, height=FRAME_SIZE)
    env.reset(seed=0)
    return env


class MujocoFrames:
    """Frames rendered by MuJoCo (exact, slow)."""

    def __init__(self, maze: str):
        self.maze, self.env = maze, pixel_env(maze)

    def render(self, xy) -> np.ndarray:
        """The (64, 64, 3) uint8 frame with the ball at `xy`."""
        u = self.env.unwrapped
        u.set_xy(np.asarray(xy, dtype=np.float64))
        return u.render().copy()

    def render_batch(self, xys) -> np.ndarray:
        return np.stack([self.render(xy) for xy in np.asarray(xys)])

    def close(self) -> None:
        self.env.close()


class Projection:
    """World (x, y) at the ball centre's height -> continuous pixel (column, row), pixel k spanning
    [k, k + 1): an affine map for a camera looking straight down (OGBench's: elevation -90)."""

    def __init__(self, lookat, distance: float, fovy_degrees: float, height: float, size: int = FRAME_SIZE):
        self.lookat, self.size = np.asarray(lookat[:2], dtype=np.float64), size
        self.scale = (size / 2) / ((distance - height) * math.tan(math.radians(fovy_degrees) / 2))

    def pixel(self, xy) -> np.ndarray:
        xy = np.asarray(xy, dtype=np.float64)
        d = xy - self.lookat
        return np.stack([self.size / 2 + self.scale * d[..., 0], self.size / 2 - self.scale * d[..., 1]], -1)

    def world(self, pixel) -> np.ndarray:
        p = np.asarray(pixel, dtype=np.float64)
        return self.lookat + np.stack([(p[..., 0] - self.size / 2), -(p[..., 1] - self.size / 2)], -1) / self.scale


class BallCompositor:
    """Frames as the static background with the ball's pre-rendered sprite composited in.

    Arrays: background (64, 64, 3) and its depth (64, 64), `top_depth` the walls' tops' depth; per
    anchor a and phase (i, j): C (w, w, 3) and T (w, w) in a window of w pixels whose top-left
    pixel is the anchor's pixel minus `half`; `anchors` (A, 2) integer pixel (column, row) each.
    """

    def __init__(self, maze: str, arrays: dict, projection: Projection, phases: int, half: int):
        self.maze, self.arrays, self.projection, self.phases, self.half = maze, arrays, projection, phases, half
        self.background = arrays["background"].astype(np.float32)
        self.wall_top = arrays["background_depth"] < arrays["top_depth"] + 1e-3  # pixels the ball is under

    # --- building ---------------------------------------------------------------------------
    @classmethod
    def build(cls, maze: str, anchor_spacing: float = 2.0, phases: int = 4, progress: bool = True) -> "BallCompositor":
        """Render the background and every sprite with MuJoCo (minutes; `save` and `for_maze` keep them).

        anchor_spacing: world units between the anchors sprites are rendered at; phases: sub-pixel
        positions per pixel and axis (4: quarter pixels)."""
        import mujoco

        env = pixel_env(maze)
        u, m = env.unwrapped, env.unwrapped.model
        renderer, camera = u.custom_renderer, u.custom_camera
        ball = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "pointbody")
        walls = [g for g in range(m.ngeom) if (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "").startswith("block_")]
        top = float(max(m.geom_pos[g, 2] + m.geom_size[g, 2] for g in walls))

        def render(xy, depth=False):
            u.set_xy(np.asarray(xy, dtype=np.float64))
            if depth:
                renderer.enable_depth_rendering()
            renderer.update_scene(u.data, camera=camera)
            out = renderer.render().copy()
            if depth:
                renderer.disable_depth_rendering()
            return out

        background, background_depth = render(FAR).astype(np.float32), render(FAR, depth=True)
        u.set_xy(np.zeros(2))
        height = float(u.data.geom_xpos[ball][2])
        radius = float(m.geom_size[ball][0])
        projection = Projection(camera.lookat, camera.distance, m.vis.global_.fovy, height)
        half = math.ceil(2 * radius * projection.scale) + 1
        # the ball alone over a plain floor: walls sunk below it, the floor's texture off
        for g in walls:
            m.geom_pos[g, 2] -= 100.0
        floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, "grid")
        m.mat_texid[floor] = -1

        def plain(colour, xy):
            m.mat_rgba[floor] = (*colour, 1.0)
            return render(xy).astype(np.float32)

        white_floor, black_floor = plain((1, 1, 1), FAR), plain((0, 0, 0), FAR)
        extent_x = (-u._offset_x, (u.maze_map.shape[1] - 1) * u._maze_unit - u._offset_x)
        extent_y = (-u._offset_y, (u.maze_map.shape[0] - 1) * u._maze_unit - u._offset_y)
        xs = np.arange(extent_x[0], extent_x[1] + 1e-9, anchor_spacing)
        ys = np.arange(extent_y[0], extent_y[1] + 1e-9, anchor_spacing)
        # anchors in view, a window's half inside the border (a sprite must be rendered whole)
        grid = np.floor(projection.pixel(np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2))).astype(int)
        anchors = np.unique(grid.clip(half, FRAME_SIZE - 1 - half), axis=0)
        w = 2 * half + 1
        shape = (len(anchors), phases, phases, w, w)
        C, T = np.zeros(shape + (3,), np.float32), np.ones(shape, np.float32)
        jobs = [(a, i, j) for a in range(len(anchors)) for i in range(phases) for j in range(phases)]
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=len(jobs), desc=f"visual-pointmaze-{maze}: ball sprites (rendered once)")
        for a, i, j in jobs:
            col, row = anchors[a]
            xy = projection.world(np.array([col + (i + 0.5) / phases, row + (j + 0.5) / phases]))
            on_white, on_black = plain((1, 1, 1), xy), plain((0, 0, 0), xy)
            r0, c0 = row - half, col - half
            win = _window(r0, c0, w)
            t = ((on_white - on_black)[win] / np.maximum(white_floor - black_floor, 1.0)[win]).mean(-1).clip(0, 1)
            C[a, i, j], T[a, i, j] = _pad(on_black[win] - t[..., None] * black_floor[win], r0, c0, w, 0.0), \
                _pad(t, r0, c0, w, 1.0)
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
        env.close()
        arrays = dict(background=background.round().astype(np.uint8), background_depth=background_depth,
                      anchors=anchors, C=C, T=T, top_depth=np.float32(camera.distance - top),
                      geometry=np.array([*projection.lookat, camera.distance, m.vis.global_.fovy, height]),
                      settings=np.array([anchor_spacing, phases, half]))
        return cls(maze, arrays, projection, phases, half)

    def save(self, path: Path) -> None:
        """Atomically, compressed, the sprites as float16 (C in 0..255 to 1/8, T to 1/2048)."""
        tmp = atomic_path(Path(path))
        small = {k: v.astype(np.float16) if k in ("C", "T") else v for k, v in self.arrays.items()}
        try:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **small)
            commit(tmp, Path(path))
        finally:
            tmp.unlink(missing_ok=True)

    @classmethod
    def load(cls, maze: str, path: Path) -> "BallCompositor":
        arrays = {k: v.astype(np.float32) if k in ("C", "T") else v for k, v in np.load(path).items()}
        lx, ly, distance, fovy, height = arrays["geometry"]
        _, phases, half = arrays["settings"]
        return cls(maze, arrays, Projection((lx, ly), distance, fovy, height), int(phases), int(half))

    @staticmethod
    def sprites_path(maze: str, root: Path | None = None) -> Path:
        """Where `for_maze` finds (or puts) `maze`'s sprites: the committed file, else the cache's."""
        name = f"pointmaze-{maze}.npz"
        if root is None and (SPRITES / name).exists():
            return SPRITES / name
        return Path(root or cache_dir()) / "sprites" / name

    @classmethod
    def for_maze(cls, maze: str, root: Path | None = None, progress: bool = True) -> "BallCompositor":
        """The compositor of `maze`: its committed sprites (SPRITES, `python -m mctd sprites`), else
        those in the dataset cache, else built there on first use (minutes; written atomically)."""
        path = cls.sprites_path(maze, root)
        if path.exists():
            return cls.load(maze, path)
        out = cls.build(maze, progress=progress)
        out.save(path)
        return out

    # --- rendering --------------------------------------------------------------------------
    def render(self, xy) -> np.ndarray:
        """The (64, 64, 3) uint8 frame with the ball at world position `xy`."""
        return self.render_batch(np.asarray(xy, dtype=np.float64)[None])[0]

    def render_batch(self, xys) -> np.ndarray:
        """(N, 64, 64, 3) uint8 frames, one per world position in `xys` (N, 2)."""
        xys = np.asarray(xys, dtype=np.float64).reshape(-1, 2)
        frames = np.repeat(self.background[None], len(xys), axis=0)
        pix = self.projection.pixel(xys)
        p, w, a = self.phases, 2 * self.half + 1, self.arrays
        # the ball centre's pixel and its phase in [0, phases)
        phase = np.floor((pix - np.floor(pix)) * p).astype(int).clip(0, p - 1)
        centre = np.floor(pix).astype(int)
        anchors = a["anchors"]
        nearest = np.argmin(((centre[:, None, :] - anchors[None]) ** 2).sum(-1), axis=1)
        size = frames.shape[1]
        for n in range(len(xys)):
            k, (i, j) = nearest[n], phase[n]
            col, row = centre[n]
            r0, c0 = row - self.half, col - self.half
            rs, cs = _window(r0, c0, w, size)
            if rs.start >= rs.stop or cs.start >= cs.stop:
                continue  # the ball is outside the view
            ws = (slice(rs.start - r0, rs.stop - r0), slice(cs.start - c0, cs.stop - c0))
            bg = frames[n, rs, cs]
            composite = a["C"][k, i, j][ws] + a["T"][k, i, j][ws][..., None] * bg
            frames[n, rs, cs] = np.where(self.wall_top[rs, cs, None], bg, composite)
        return frames.round().clip(0, 255).astype(np.uint8)

    def close(self) -> None:
        pass


def ball_centroid(frames: np.ndarray, background: np.ndarray) -> np.ndarray:
    """(N, 2) pixel (column, row) centroid of each frame's difference from the background (NaN
    where the ball is hidden)."""
    w = np.abs(frames.astype(np.float32) - background.astype(np.float32)).sum(-1)
    rows, cols = np.mgrid[: w.shape[1], : w.shape[2]]
    total = w.sum((1, 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.stack([(w * cols).sum((1, 2)) / total, (w * rows).sum((1, 2)) / total], -1)


def wall_clearance(maze_map: np.ndarray, xys, unit: float = 4.0, offset: float = 4.0) -> np.ndarray:
    """(N,) distance from each position to the nearest wall block (cell (i, j) centred at
    (unit j - offset, unit i - offset)); the ball fits where it is at least its radius."""
    walls = np.argwhere(np.asarray(maze_map) == 1)
    xys = np.asarray(xys, dtype=np.float64).reshape(-1, 2)
    dx = np.maximum(np.abs(xys[:, None, 0] - (unit * walls[None, :, 1] - offset)) - unit / 2, 0)
    dy = np.maximum(np.abs(xys[:, None, 1] - (unit * walls[None, :, 0] - offset)) - unit / 2, 0)
    return np.hypot(dx, dy).min(1)


def probe_positions(maze_map: np.ndarray, n: int, seed: int = 0, unit: float = 4.0, offset: float = 4.0,
                    radius: float = 0.7, gap: float = 0.05) -> np.ndarray:
    """(n, 2) ball positions the ball can take, a third each anywhere in a free cell, against a
    wall (`gap` from it) and in a corner between two walls: where a renderer is tested."""
    rng = np.random.default_rng(seed)
    maze_map = np.asarray(maze_map)
    free = np.argwhere(maze_map == 0)
    reach = unit / 2 - radius - gap   # farthest the centre gets from its cell's centre
    steps = np.array([(1, 0), (-1, 0), (0, 1), (0, -1)])  # (di, dj)
    out = []
    while len(out) < n:
        i, j = free[rng.integers(len(free))]
        centre = np.array([j * unit - offset, i * unit - offset], dtype=np.float64)
        walls = [s for s in steps if maze_map[i + s[0], j + s[1]] == 1]
        kind = len(out) % 3
        if kind == 0 or not walls:
            out.append(centre + rng.uniform(-reach, reach, 2))
            continue
        push = np.zeros(2)
        chosen = [walls[rng.integers(len(walls))]]
        if kind == 2:
            across = [s for s in walls if s[0] != chosen[0][0] and s[1] != chosen[0][1]]
            if not across:
                continue
            chosen.append(across[rng.integers(len(across))])
        for di, dj in chosen:
            push += np.array([dj, di]) * reach
        free_axis = np.array([c == 0 for c in push], dtype=np.float64)
        out.append(centre + push + free_axis * rng.uniform(-reach, reach, 2))
    return np.array(out)


def fidelity(compositor: "BallCompositor", reference: MujocoFrames, positions) -> dict:
    """How the compositor's frames differ from MuJoCo's at `positions` (N, 2): per-pixel absolute
    error (mean, 99.9th percentile, max, share of pixels off by more than 32 of 255), the ball's
    centroid offset in pixels (median, max), and, for scale, MuJoCo against itself with the ball
    moved 1/8 pixel (its 4x multisampling makes a frame a step function of the ball's position);
    and both renderers' frames per second on these positions (the compositor's the median of 5
    runs, MuJoCo's one run)."""
    import time

    positions = np.asarray(positions, dtype=np.float64)

    def timed(render):
        seconds = []
        for _ in range(5):
            t0 = time.perf_counter()
            out = render(positions)
            seconds.append(time.perf_counter() - t0)
        return out, len(positions) / float(np.median(seconds))

    ours, fps_ours = timed(compositor.render_batch)
    t0 = time.perf_counter()
    true = reference.render_batch(positions)
    fps_true = len(positions) / (time.perf_counter() - t0)  # MuJoCo: one run (minutes for 5)
    nudge = np.array([1.0, 1.0]) / (8 * compositor.projection.scale)
    moved = reference.render_batch(positions + nudge)
    err = np.abs(ours.astype(np.int16) - true.astype(np.int16))
    self_err = np.abs(moved.astype(np.int16) - true.astype(np.int16))
    bg = compositor.arrays["background"]
    offset = np.linalg.norm(ball_centroid(ours, bg) - ball_centroid(true, bg), axis=-1)
    offset = offset[~np.isnan(offset)]
    return dict(frames=len(positions), mean_abs=float(err.mean()), p999_abs=float(np.percentile(err, 99.9)),
                max_abs=int(err.max()), share_over_32=float((err > 32).mean()),
                centroid_px_median=float(np.median(offset)), centroid_px_max=float(offset.max()),
                mujoco_eighth_px_mean_abs=float(self_err.mean()), mujoco_eighth_px_max_abs=int(self_err.max()),
                composite_fps=fps_ours, mujoco_fps=fps_true, speedup=fps_ours / fps_true)


def _window(r0: int, c0: int, w: int, size: int = FRAME_SIZE):
    return slice(max(r0, 0), min(r0 + w, size)), slice(max(c0, 0), min(c0 + w, size))


def _pad(values: np.ndarray, r0: int, c0: int, w: int, fill: float, size: int = FRAME_SIZE) -> np.ndarray:
    """A window cut at the image border, put back into its full w x w place (the rest `fill`)."""
    out = np.full((w, w) + values.shape[2:], fill, dtype=np.float32)
    out[max(r0, 0) - r0: min(r0 + w, size) - r0, max(c0, 0) - c0: min(c0 + w, size) - c0] = values
    return out


def sprites_id(maze: str) -> str:
    """The identity of `maze`'s sprites (first 12 hex digits of their file's SHA-256; episode keys hold it)."""
    import hashlib

    return hashlib.sha256(BallCompositor.sprites_path(maze).read_bytes()).hexdigest()[:12]


def frame_renderer(maze: str, renderer: str = "composite", **kwargs):
    """The frames of `maze` by `renderer` (RENDERERS): the compositor (default) or MuJoCo."""
    if renderer not in RENDERERS:
        raise choice("renderer", renderer, RENDERERS)
    return BallCompositor.for_maze(maze, **kwargs) if renderer == "composite" else MujocoFrames(maze)
